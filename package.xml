<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Lets the repository build unchanged in a colcon workspace (ROS 2): a plain CMake package
     (build_type cmake) that rosdep can resolve. Keep <version> equal to project(VERSION). -->
<package format="3">
  <name>sensorimotor</name>
  <version>0.1.0</version>
  <description>
    Developmental sensorimotor algorithms for robots: motion saliency, log-polar blobs,
    visuomotor correlation and memory, motor babbling, image-Jacobian servoing, EM
    segmentation, naive-Bayes saliency, egomotion, topological navigation. Plain Eigen and
    OpenCV types in and out; robot I/O through small abstract interfaces.
  </description>
  <maintainer email="sensorimotor@users.noreply.github.com">sensorimotor developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/sensorimotor/sensorimotor</url>

  <buildtool_depend>cmake</buildtool_depend>
  <buildtool_depend>pkg-config</buildtool_depend>

  <depend>eigen</depend>
  <depend>libopencv-dev</depend>

  <!-- Only for the tests and benchmarks (colcon build -\-cmake-args -DBUILD_TESTING=OFF skips both). -->
  <test_depend>gtest</test_depend>
  <test_depend>gmock</test_depend>
  <test_depend>benchmark</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
