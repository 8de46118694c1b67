# tourgen::experiments: the bench's experiments as a library, on the paper's scenario.
tourgen_test(test_experiments SOURCES test_experiments.cpp LIBS tourgen::experiments)
