# Linux video capture (V4L2) through a syscall seam; only kernel headers needed.
target_sources(pinhole_drivers PRIVATE v4l2_detector.cpp)
