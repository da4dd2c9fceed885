#pragma once
/// \file
/// segmentation: figure/ground segmentation of a held object from 001 §III — per-pixel colour
/// (and disparity) background Gaussians (eq. 12–13), a hand colour mixture (eq. 14), the
/// object's spatial Gaussian (eq. 15) and an outlier process mixed per pixel (eq. 16) and
/// fitted by EM (eq. 17–22), with the object warped into a constant window (Fig. 5).

#include <sensorimotor/segmentation/background_model.hpp>
#include <sensorimotor/segmentation/color_gmm.hpp>
#include <sensorimotor/segmentation/smoothing.hpp>
#include <sensorimotor/segmentation/snapshot_segmenter.hpp>
