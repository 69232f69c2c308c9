bedmix_test(test_core SOURCES test_strings.cpp test_rng.cpp test_named.cpp test_binary_io.cpp test_background_task.cpp DEPENDS bedmix::core)
