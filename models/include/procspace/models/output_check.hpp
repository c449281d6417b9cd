// Checks a command's output paths before any work, so that no output destroys an input and every output
// can be written (docs/RELIABILITY.md). Paths are compared canonically: symlinks, '.' and '..' resolved.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace procspace {

enum class OutputKind {
  kFile,        // one file, replaced atomically
  kFolder,      // a folder built aside and swapped in (write_directory_atomically): replaces what is there
  kFolderInto,  // a folder created if needed and written into (resumable or multi-file outputs)
};

// A path a command reads or writes; `option` names it in messages ("--out", "dataset"). Empty paths are
// skipped (an option not given).
struct PathUse {
  std::string option, path;
};

struct OutputPath {
  OutputPath(std::string option_, std::string path_, OutputKind kind_ = OutputKind::kFile,
             std::vector<std::string> extensions_ = {})
      : option(std::move(option_)), path(std::move(path_)), kind(kind_), extensions(std::move(extensions_)) {}
  std::string option, path;
  OutputKind kind;
  std::vector<std::string> extensions;  // kFile: the allowed extensions (".png"); empty: any
};

// Throws Error, one line naming the option and path, when an output
// - is an input, lies inside an input folder, or is a folder that would replace one holding an input;
// - names the same path as another output;
// - kFile: is a folder or not a regular file, has another extension, or its folder is missing or not
//   writable;
// - kFolder / kFolderInto: is an existing file ("would replace an existing file"), or the nearest existing
//   folder above it is not writable; kFolder also: is a non-empty folder without a manifest.json (it is
//   no earlier output of ours and would be replaced).
// Writability is probed by creating and removing a file in the folder.
void check_outputs(const std::vector<PathUse>& inputs, const std::vector<OutputPath>& outputs);

// The .mtl file write_obj writes beside an .obj path (the path itself for other extensions).
std::string obj_material_path(const std::string& obj_path);

}  // namespace procspace
