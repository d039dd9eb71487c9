anamorph_add_test(optics_tests
  SOURCES
    artifacts_test.cpp
    deform_test.cpp
    folds_test.cpp
    installation_test.cpp
    medium_tracking_test.cpp
    optimize_test.cpp
    pattern_search_test.cpp
    povray_check_test.cpp
    refraction_test.cpp
    sculpt_test.cpp
    shapes_test.cpp
    smoothing_test.cpp
    snell_test.cpp
    stretch_test.cpp
    spherical_mirror_test.cpp
  LIBS anamorph::optics nlohmann_json::nlohmann_json)
