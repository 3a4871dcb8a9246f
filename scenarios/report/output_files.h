#pragma once
// Output files of the commands (report.json, gantt.svg, mission.jsonl, trace.log, videos):
// every path is checked before anything is written, and a set of files is written through
// temporary files renamed into place only once all of them are written, so bad input or a
// failed write never leaves a half-written output under its final name.

#include <string>
#include <vector>

namespace tstsim::scenarios {

/// One output: where it goes and its whole text.
struct OutputFile {
  std::string path;
  std::string text;
};

/// Makes `dir` a folder outputs can be written into: created (with its parents) when missing.
/// InputError at `option` (e.g. "--out") naming the real cause when it is a file, cannot be
/// created, or a file cannot be created inside it.
void prepare_output_dir(const std::string& dir, const std::string& option);

/// Checks that the file `path` can be written atomically (through `path` + ".tmp"): neither is a
/// folder, its folder exists (created when missing) and a file can be created there. InputError
/// at `option` naming the cause otherwise. Leaves no file behind.
void check_output_file(const std::string& path, const std::string& option);

/// Writes every file: all texts to their temporary files first, then each renamed over its
/// final name. When a write fails no temporary file is left and no output is replaced; only a
/// rename failing after all writes succeeded (which the checks above make unlikely) can leave
/// the files renamed before it in place. InputError at `option` naming the file and the cause.
void write_files_atomic(const std::vector<OutputFile>& files, const std::string& option);

}  // namespace tstsim::scenarios
