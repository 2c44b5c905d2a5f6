// The files a run writes, all or nothing: each output is checked before anything is rendered,
// written under a private staging folder beside its target (mkdtemp: a name no one can predict or
// plant, mode 0700) by the writers, which write every file atomically (scene/atomic_write.h), and
// moved into place by rename() only once every output has been written, the folders flushed after.
// rename() replaces a symlink found at a target instead of writing through it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"

namespace stepmap {

struct OutputTarget {
    std::string option;             // "--out", "--dump-grid": starts the error messages
    std::filesystem::path path;     // a file, or the folder `files` go into
    std::vector<std::string> files; // empty: `path` is the file; else the names written into folder `path`
};

// Whether two targets would write the same file (the same path, a file that is also a folder
// target, or a file among a folder target's files). A mistake on the command line: the error
// names both options.
Status checkDistinctOutputs(const std::vector<OutputTarget>& targets);

// A private folder (mode 0700) beside `target`, named .stepmap-XXXXXX by mkdtemp. The caller
// removes it. Errors name the target and say whether its folder is missing or not writable.
Expected<std::filesystem::path> makeStagingFolder(const std::filesystem::path& target, const std::string& option);

class OutputFiles {
  public:
    OutputFiles() = default;
    OutputFiles(const OutputFiles&) = delete;
    OutputFiles& operator=(const OutputFiles&) = delete;
    ~OutputFiles(); // removes every staging folder that was not committed

    // Checks every target (a file target: its folder exists and is writable, the target is not a
    // folder; a folder target: it is not a file or a symlink, its parent exists and is writable)
    // and makes its staging folder. On an error nothing is left behind.
    Status prepare(const std::vector<OutputTarget>& targets);

    // Where the writer of target i writes: the staged file for a file target, the staged folder
    // for a folder target.
    std::filesystem::path staged(size_t i) const;

    // Moves every staged output into place (a folder target that did not exist is renamed in whole;
    // one that did gets its files renamed into it) and removes the staging folders.
    Status commit();

  private:
    struct Entry {
        OutputTarget target;
        std::filesystem::path stage;
    };
    std::vector<Entry> entries_;
};

} // namespace stepmap
