# Dependencies of the library itself (the installed config repeats these lines).
# Everything comes from the system: Debian's libeigen3-dev and libopencv-dev.

# video: calcOpticalFlowPyrLK for the egomotion module's FlowTracker.
set(SENSORIMOTOR_OPENCV_COMPONENTS core imgproc video)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS ${SENSORIMOTOR_OPENCV_COMPONENTS})

# Warnings applied PRIVATE to every target of ours (never to consumers). The presets add
# -Werror through the hidden "strict" base preset.
set(SENSORIMOTOR_WARNINGS
    -Wall
    -Wextra
    -Wpedantic
    -Wshadow
    -Wnon-virtual-dtor
    -Woverloaded-virtual
    -Wcast-align
    -Wimplicit-fallthrough)
