// Outputs are written to a temporary file beside the target and renamed into place on
// commit(), so an interrupted or failed run never leaves a truncated file; an uncommitted
// OutputFile removes its temporary on destruction.
#pragma once

#include <string>

namespace hrad {

class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Where to write: a file in the target's folder, unique to this process.
  const std::string& temp_path() const { return temp_; }
  const std::string& path() const { return path_; }
  // Renames the temporary onto the target. Throws InputError if that fails.
  void commit();

 private:
  std::string path_, temp_;
  int slot_ = -1;  // in the registry the signal handler cleans up
  bool committed_ = false;
};

// Installs SIGINT and SIGTERM handlers that remove every uncommitted temporary and exit with
// status 130 (SIGINT) or 143 (SIGTERM): an interrupted run stops at once and leaves no
// partial file, since targets only ever appear by rename.
void install_interrupt_cleanup();

// Writes text through an OutputFile. Throws InputError naming the path if it cannot.
void write_text_file(const std::string& path, const std::string& text);

// A generated scene's OBJ path and the material library beside it: the same name with .mtl,
// and that name as the OBJ's mtllib line gives it. Throws InputError unless obj ends in .obj.
struct ObjOutput {
  std::string obj, mtl, mtl_name;
};
ObjOutput obj_output(const std::string& obj);

}  // namespace hrad
