p25_library(p25_base SOURCES status.cc file_io.cc json_writer.cc md5.cc)
