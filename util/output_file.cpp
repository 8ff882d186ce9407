#include "util/output_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "util/check.h"

namespace hrad {
namespace {

// Temporaries the signal handler must remove. Fixed storage: a handler may not allocate or
// lock, so it reads only slots whose `ready` flag was published after the path was written.
constexpr int kSlots = 64;
char temp_paths[kSlots][4096];
std::atomic<bool> slot_taken[kSlots];
std::atomic<bool> slot_ready[kSlots];

int register_temp(const std::string& path) {
  if (path.size() >= sizeof temp_paths[0]) return -1;
  for (int k = 0; k < kSlots; ++k) {
    bool expected = false;
    if (slot_taken[k].compare_exchange_strong(expected, true)) {
      std::memcpy(temp_paths[k], path.c_str(), path.size() + 1);
      slot_ready[k].store(true, std::memory_order_release);
      return k;
    }
  }
  return -1;  // more than kSlots outputs at once: still removed on normal exit, not on signal
}

void unregister_temp(int k) {
  if (k < 0) return;
  slot_ready[k].store(false, std::memory_order_release);
  slot_taken[k].store(false, std::memory_order_release);
}

extern "C" void cleanup_and_exit(int sig) {
  for (int k = 0; k < kSlots; ++k) {
    if (slot_ready[k].load(std::memory_order_acquire)) ::unlink(temp_paths[k]);
  }
  const char msg[] = "hrad: interrupted; no output written\n";
  [[maybe_unused]] const ssize_t n = ::write(2, msg, sizeof msg - 1);
  ::_exit(128 + sig);
}

}  // namespace

void install_interrupt_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = cleanup_and_exit;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  const auto slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  static std::atomic<int> serial{0};
  temp_ = dir + "." + base + ".tmp" + std::to_string(::getpid()) + "." +
          std::to_string(serial.fetch_add(1));
  slot_ = register_temp(temp_);
}

OutputFile::~OutputFile() {
  if (!committed_) std::remove(temp_.c_str());
  unregister_temp(slot_);
}

void OutputFile::commit() {
  // Test hook: hold the finished temporary this many milliseconds before the rename, so a test
  // can interrupt a run at its most delicate moment.
  if (const char* hold = std::getenv("HRAD_TEST_HOLD_OUTPUT_MS")) ::usleep(1000u * std::atoi(hold));
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp_.c_str());
    throw input_error(path_, 0, "cannot write output file: " + why);
  }
  committed_ = true;
  unregister_temp(slot_);
  slot_ = -1;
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

ObjOutput obj_output(const std::string& obj) {
  const size_t dot = obj.rfind('.'), slash = obj.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash) ||
      obj.substr(dot) != ".obj") {
    throw InputError(obj + ": the output must be a .obj file");
  }
  ObjOutput out{obj, obj.substr(0, dot) + ".mtl", ""};
  out.mtl_name = slash == std::string::npos ? out.mtl : out.mtl.substr(slash + 1);
  return out;
}

}  // namespace hrad
