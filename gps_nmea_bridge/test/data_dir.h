// Where the real recordings are: $IMU_STACK_DATA_DIR wins over the compile definition.
#pragma once

#include <cstdlib>
#include <string>
#include <sys/stat.h>

inline std::string data_dir() {
  if (const char* env = std::getenv("IMU_STACK_DATA_DIR")) return env;
#ifdef IMU_STACK_DATA_DIR
  return IMU_STACK_DATA_DIR;
#else
  return "";
#endif
}

inline bool file_exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}
