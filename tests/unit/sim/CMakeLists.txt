# Unit tests of the simulated confocal; every figure is measured from rendered images.
# pinhole_add_test passes LABELS as one quoted list to gtest_discover_tests, which
# keeps only the first label; the directory label makes `ctest -L sim` select these.
set_property(DIRECTORY PROPERTY LABELS sim)
pinhole_add_test(pinhole_sim_tests
  SOURCES
    blur_test.cpp
    devices_test.cpp
    faults_test.cpp
    noise_test.cpp
    physics_test.cpp
    specimen_test.cpp
    time_course_test.cpp
    truth_test.cpp
    test_profile.cpp
  LIBS pinhole_sim
  LABELS unit sim
)
