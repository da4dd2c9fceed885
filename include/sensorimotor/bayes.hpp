#pragma once
/// \file
/// bayes: the blob saliency features of 002 Table 1, the anticipation features of Table 2,
/// nearest-prototype discretisation and the naive-Bayes network Object → B_i → O_i that picks
/// the most likely blob with its probability p_o and margin p_d (eq. 5–7).

#include <sensorimotor/bayes/anticipation_features.hpp>
#include <sensorimotor/bayes/blob_features.hpp>
#include <sensorimotor/bayes/discretizer.hpp>
#include <sensorimotor/bayes/naive_bayes_net.hpp>
