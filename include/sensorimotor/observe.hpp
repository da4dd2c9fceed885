#pragma once
/// \file
/// observe: the object-observation loop of 001 §II–III — bring a grasped object to the image
/// centre at the right size, rotate it in depth over the view sphere and take EM-segmented
/// snapshots every few degrees of view change, through the robot interfaces.

#include <sensorimotor/observe/object_observer.hpp>
