#pragma once
// An output path checked before a command writes anything (docs/workflow.md, "The output folder"): the folder
// it names must be creatable and writable, so that a bad --out is a usage error naming the path and the
// reason (exit 2), not an internal error once the work has begun.
#include <filesystem>
#include <string>

namespace pdamp::io {

/// Throws pdamp::Error "<option> <folder>: <reason>" unless `folder` exists as a folder pdamp can write in,
/// or can be created: its nearest existing ancestor is a folder, and a probe folder can be made and removed
/// there. Creates nothing that stays. `as_given`: the option's value as the message names it (default
/// `folder`; a packing file's folder is checked for the file).
void check_output_folder(const std::filesystem::path& folder, const std::string& option,
                         const std::filesystem::path& as_given = {});

}  // namespace pdamp::io
