# Unit tests of the util library.
fedem_add_test(NAME test_json_writer SOURCES test_json_writer.cc LIBS util LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_util SOURCES test_util.cc LIBS util LABELS unit TIMEOUT 60)
