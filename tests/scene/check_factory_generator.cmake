# ctest: tools/factory/make_factory.py must reproduce models/factory.wrl byte for byte
# (the model is generated; a hand edit would be lost at the next generation).
execute_process(COMMAND ${PYTHON} ${SOURCE_DIR}/tools/factory/make_factory.py -o ${OUT}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "make_factory.py failed (${rc})")
endif()
file(SHA256 ${OUT} generated)
file(SHA256 ${SOURCE_DIR}/models/factory.wrl committed)
if(NOT generated STREQUAL committed)
  message(FATAL_ERROR "models/factory.wrl differs from what tools/factory/make_factory.py writes; "
                      "change the generator and run it instead of editing the model")
endif()
