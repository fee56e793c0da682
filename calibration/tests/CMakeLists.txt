embank_add_test(calibration_tests
  SOURCES element_test.cpp csv_test.cpp
  LIBS embank_calibration
  LABELS unit)
embank_add_test(calibration_system_tests
  SOURCES system_test.cpp
  LIBS embank_calibration
  LABELS unit)
