#include "scene/output_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "scene/check.h"

namespace hrad {

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  const auto slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  temp_ = dir + "." + base + ".tmp" + std::to_string(::getpid());
}

OutputFile::~OutputFile() {
  if (!committed_) std::remove(temp_.c_str());
}

void OutputFile::commit() {
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp_.c_str());
    throw input_error(path_, 0, "cannot write output file: " + why);
  }
  committed_ = true;
}

void write_text_file(const std::string& path, const std::string& text) {
  OutputFile out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    if (!f) throw input_error(path, 0, "cannot open output file for writing (does the folder exist?)");
    f << text;
    f.flush();
    if (!f) throw input_error(path, 0, "failed while writing output file");
  }
  out.commit();
}

}  // namespace hrad
