// Scene files with one mistake each, and where the error message must point: shared by the
// import tests (tests/scene) and the command-line tests (tests/apps).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrad::testing {

inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Warnings one a line, for failure messages.
inline std::string all(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += s + "\n";
  return out;
}

struct BadInput {
  std::string name;     // test label
  std::string obj;      // text of test.obj
  std::string mtl;      // text of test.mtl (always written)
  std::string file;     // "test.obj" or "test.mtl": the file the message must name
  int line;             // the line it must name
  std::string problem;  // a part of the message that says what is wrong
};

// Lines 1-2 name the library and material; lines 3-6 are a unit square's vertices.
inline const char* kHead = "mtllib test.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
inline const char* kGoodMtl =
    "newmtl white\nKd 0.5 0.5 0.5\nnewmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n";

inline std::vector<BadInput> bad_inputs() {
  const std::string head = kHead, mtl = kGoodMtl;
  return {
      {"MissingMtl", "mtllib nothere.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", mtl,
       "test.obj", 1, "nothere.mtl"},
      {"UnknownMaterial", head + "usemtl chrome\nf 1 2 3 4\n", mtl, "test.obj", 7,
       "unknown material 'chrome'"},
      {"NoMaterial", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", mtl, "test.obj", 4, "no material"},
      {"IndexOutOfRange", head + "f 1 2 9\n", mtl, "test.obj", 7, "vertex index 9 is out of range"},
      {"NegativeIndexOutOfRange", head + "f -1 -2 -7\n", mtl, "test.obj", 7,
       "vertex index -7 is out of range"},
      {"IndexZero", head + "f 0 1 2\n", mtl, "test.obj", 7, "index 0 is invalid"},
      {"TexcoordOutOfRange", head + "vt 0 0\nf 1/1 2/2 3/1\n", mtl, "test.obj", 8,
       "texture coordinate index 2 is out of range"},
      {"NormalOutOfRange", head + "vn 0 0 1\nf 1//1 2//1 3//4\n", mtl, "test.obj", 8,
       "normal index 4 is out of range"},
      {"NanCoordinate", head + "v nan 0 0\nf 1 2 5\n", mtl, "test.obj", 7, "not finite"},
      {"InfiniteCoordinate", head + "v 0 1e999 0\nf 1 2 5\n", mtl, "test.obj", 7, "not finite"},
      {"TwoDistinctVertices", head + "f 1 2 2\n", mtl, "test.obj", 7,
       "fewer than three distinct vertices"},
      {"TwoVertices", head + "f 1 2\n", mtl, "test.obj", 7, "at least three vertices"},
      {"ZeroArea", head + "v 2 0 0\nf 1 2 5\n", mtl, "test.obj", 8, "zero area"},
      {"UnknownStatement", head + "vp 0.5 0.5\nf 1 2 3\n", mtl, "test.obj", 7,
       "unknown statement 'vp'"},
      {"UnparsableNumber", head + "v 1 zwei 3\nf 1 2 3\n", mtl, "test.obj", 7,
       "cannot read 'zwei' as a number"},
      {"WrongFieldCount", head + "v 1 2\nf 1 2 3\n", mtl, "test.obj", 7, "needs three coordinates"},
      {"BadFaceVertex", head + "f 1 2/x 3\n", mtl, "test.obj", 7, "as a face vertex"},
      {"ReflectanceAboveOne", head + "f 1 2 3 4\n", "newmtl white\nKd 0.5 1.2 0.5\n", "test.mtl", 2,
       "outside [0, 1]"},
      {"ReflectanceNegative", head + "f 1 2 3 4\n", "newmtl white\nKd -0.1 0.5 0.5\n", "test.mtl",
       2, "outside [0, 1]"},
      {"NegativeEmission", head + "f 1 2 3 4\n", "newmtl white\nKd 0.5 0.5 0.5\nKe 1 -2 1\n",
       "test.mtl", 3, "negative"},
      {"MtlWrongFieldCount", head + "f 1 2 3 4\n", "newmtl white\nKd 0.5 0.5\n", "test.mtl", 2,
       "needs three numbers"},
      {"MtlUnparsable", head + "f 1 2 3 4\n", "newmtl white\nKd 0.5 0.5 O.5\n", "test.mtl", 2,
       "cannot read 'O.5' as a number"},
      {"MtlUnknownStatement", head + "f 1 2 3 4\n", "newmtl white\nKdd 0.5 0.5 0.5\n", "test.mtl",
       2, "unknown statement 'Kdd'"},
      {"MtlDuplicateName", head + "f 1 2 3 4\n", "newmtl white\nKd 0.5 0.5 0.5\nnewmtl white\n",
       "test.mtl", 3, "already defined"},
      {"RepeatedVertex", head + "f 1 2 3 1 4\n", mtl, "test.obj", 7, "same vertex twice"},
      {"SelfIntersectingPolygon", head + "v 0.5 -1 0\nf 1 2 3 4 5\n", mtl, "test.obj", 8,
       "crosses itself"},
  };
}

// A fresh folder under the system's temporary folder, removed with its files at the end.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "hrad_test_XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    for (const auto& f : files_) std::remove(f.c_str());
    rmdir(path_.c_str());
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) {
    const std::string p = path_ + "/" + name;
    files_.push_back(p);
    return p;
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = file(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  std::string path_;
  std::vector<std::string> files_;
};

}  // namespace hrad::testing
