#pragma once
/// \file
/// vocabulary: the purposive motor vocabulary of 003 §3 (Fig. 11, Table 2): K-means (k-means++,
/// Lloyd, best of several attempts) of (T_y, ω_z) egomotion samples into named motor words,
/// classification with outliers, dual words, automatic k by silhouette, versioned save/load.

#include <sensorimotor/vocabulary/kmeans.hpp>
#include <sensorimotor/vocabulary/motor_vocabulary.hpp>
#include <sensorimotor/vocabulary/storage.hpp>
