# Unit tests of the simulated confocal; every figure is measured from rendered images.
pinhole_add_test(pinhole_sim_tests
  SOURCES
    blur_test.cpp
    devices_test.cpp
    faults_test.cpp
    physics_test.cpp
    specimen_test.cpp
    truth_test.cpp
    test_profile.cpp
  LIBS pinhole_sim
  LABELS unit sim
)
