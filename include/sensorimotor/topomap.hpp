#pragma once
/// \file
/// topomap: the topological map of 003 §4 — omnidirectional image nodes, links labelled with
/// motor words (and their duals), the normalised SSD image distance, global localisation,
/// shortest-route planning, the "valley" rule that tells when a node is reached, the route
/// follower and a panoramic visual compass.

#include <sensorimotor/topomap/compass.hpp>
#include <sensorimotor/topomap/localizer.hpp>
#include <sensorimotor/topomap/map_builder.hpp>
#include <sensorimotor/topomap/planner.hpp>
#include <sensorimotor/topomap/route_follower.hpp>
#include <sensorimotor/topomap/ssd.hpp>
#include <sensorimotor/topomap/topological_map.hpp>
#include <sensorimotor/topomap/valley_detector.hpp>
