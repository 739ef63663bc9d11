#pragma once
// Shared pieces of the core commands: loading a diagram with overrides, reporting diagnostics,
// and the generators (block reference, JSON Schema, Graphviz) that tests call directly.
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "env.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/io_module.hpp"

namespace plcrt::cli {

const IoRegistry& standard_io();

// Loads and compiles; prints diagnostics to env.err; nullptr on error (exit code 2 set).
// What each module counted while running (IoModule::counters()), one line per entry.
void print_module_counters(Env& env, const std::vector<IoModule*>& modules);

// `root`: the diagram file already read (by a caller that looked at it first), so that it is
// not read and parsed a second time; null: read `path`. It is emptied once loaded: the loader
// copied what it needs, and the file's tree and the compiled diagram need not be in memory at
// once (a 100,000-block file's tree is tens of MB).
std::unique_ptr<Diagram> load_and_compile(Env& env, const std::string& path, const std::vector<std::string>& sets,
                                          DiagramDoc& doc, Node* root = nullptr);
void print_diagnostics(Env& env, const Diagnostics& diag);

// An output file of a command. A regular file (or a new one) is written to a temporary file
// beside it and renamed over it by commit(), so an interrupted write never leaves half a file
// where the user's file was; a symbolic link is followed and its target replaced, the link kept.
// Anything else that exists (a character or block device such as /dev/null or a terminal, a
// FIFO) is written through in place: renaming over it would replace the device with a regular
// file. The temporary is removed on every exit path: commit, destruction without commit (an
// error, an exception), and SIGINT, SIGTERM, SIGHUP or SIGQUIT while it exists.
class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();
  // Opens `path` for writing; false with a message in `error` ("cannot write 'x': ...").
  bool open(const std::string& path, std::string& error);
  std::ostream& stream() { return out_; }
  // Flushes, closes and (for a regular file) renames into place; false with a message.
  bool commit(std::string& error);
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return tmp_; }  // empty when written through

 private:
  std::string path_, target_, tmp_;
  std::ofstream out_;
  int slot_ = -1;
};

// Removes `path` if the process is killed by SIGINT/SIGTERM/SIGHUP/SIGQUIT before release.
class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& path);
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  ~TempFileGuard();  // removes the file

 private:
  std::string path_;
  int slot_ = -1;
};

// Writes a whole output file through OutputFile; prints the error and sets exit code 2.
bool write_output(Env& env, const std::string& path, const std::string& text);

// A run length given on the command line ("2", "2 s", "500 ms") as a number of scans of
// `period`: finite, at least one scan, at most kMaxRunScans. `flag` names the option in messages.
bool parse_run_length(const std::string& flag, const std::string& text, double period, std::int64_t& scans,
                      std::string& error);

// Block reference from the registry: one type, or all; Markdown or plain text.
// Where the helper scripts (plot_trace.py, plot_surface.py) are: $PLCRT_TOOLS_DIR, else the
// source tree's tools/ folder.
std::string tools_dir();

std::string block_reference(const Registry& reg, const std::string& type, bool markdown);
std::string module_reference(const IoRegistry& reg, const std::string& type, bool markdown);
// JSON Schema (draft 2020-12) of the diagram format.
std::string diagram_schema(const Registry& reg, const IoRegistry& io);
// Graphviz DOT of a compiled diagram. `show_params` names parameters whose values are drawn in
// the blocks: "kp" (every block that has one) or "ax1/pid.kp" (one block).
std::string diagram_dot(const Diagram& d, const std::vector<std::string>& show_params = {});
// True when `show` selects parameter `param` of block `block` (as diagram_dot reads it).
bool shows_param(const std::vector<std::string>& show, const std::string& block, const std::string& param);

}  // namespace plcrt::cli
