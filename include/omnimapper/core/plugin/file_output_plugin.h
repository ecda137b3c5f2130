// FileOutputPlugin: the shape most output plugins share -- a name, an
// immutable options struct, and one write(snapshot) that produces the files
// at the end of the run and, when the options say `write_on_update`, after
// every optimisation too (so a long run can be watched and an interruption
// loses nothing already optimised).
//
// Options derive from FileOutputOptions (the folder, the base name and
// write_on_update every file output has). write() runs on the
// Mapper's commit thread (see output_plugin.h) and writes atomically
// (io::AtomicFile). Custom output plugins may derive from it the same way the
// stock trajectory and graph outputs do.
#pragma once

#include <filesystem>
#include <string>
#include <utility>

#include "omnimapper/core/plugin/output_plugin.h"

namespace omnimapper::core {

/// What every file-writing output plugin is told: where, under which base
/// name (no extension, no '/'), and whether to write after every
/// optimisation too. output_dir is set by the runner from `output.dir`.
struct FileOutputOptions {
  explicit FileOutputOptions(std::string default_basename)
      : basename(std::move(default_basename)) {}
  std::filesystem::path output_dir = ".";
  std::string basename;
  bool write_on_update = false;
};

template <typename Options>
class FileOutputPlugin : public OutputPlugin {
 public:
  FileOutputPlugin(std::string name, Options options)
      : name_(std::move(name)), options_(std::move(options)) {}

  std::string name() const override { return name_; }
  Status onUpdate(const MapSnapshot& snapshot) override {
    return options_.write_on_update ? write(snapshot) : Status::Ok();
  }
  Status onFinish(const MapSnapshot& snapshot) override { return write(snapshot); }
  const Options& options() const { return options_; }

 protected:
  /// Writes every file of the plugin from `snapshot`.
  virtual Status write(const MapSnapshot& snapshot) = 0;

  const std::string name_;
  const Options options_;
};

}  // namespace omnimapper::core
