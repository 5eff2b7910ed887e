#pragma once
// The Open and Save As dialogs' logic, apart from drawing (the window lists `entries()` and forwards
// clicks): a folder's subfolders and design files, moving up and into folders, and the path a choice
// names. A folder that cannot be read keeps the last listing and says why in `error()`.
#include <filesystem>
#include <string>
#include <vector>

namespace plushie::designer {

class FileBrowser {
 public:
  struct Entry {
    std::string name;
    bool folder = false;
  };

  // Lists `folder` (made absolute); false with error() set when it cannot be read.
  bool open(const std::filesystem::path& folder);
  // Lists the current folder again (files may have come or gone).
  void refresh() { open(folder_); }
  // The parent folder (nothing happens at the root).
  bool up();
  // Picks an entry by name: ".." goes up and a folder is entered (both return false: nothing chosen
  // yet); a file, or a name that is not listed (a new file for Save As), sets `chosen()` and returns
  // true. An empty name, ".", or one with a '/' is refused with error().
  bool pick(const std::string& name);

  const std::filesystem::path& folder() const { return folder_; }
  const std::vector<Entry>& entries() const { return entries_; }  // folders first, then files, by name
  const std::filesystem::path& chosen() const { return chosen_; }
  const std::string& error() const { return error_; }

  std::string extension = ".json";  // files listed; folders always are
  bool show_hidden = false;         // names starting with '.'
  size_t max_entries = 5000;        // a huge folder lists this many, and says so in error()

 private:
  std::filesystem::path folder_;
  std::vector<Entry> entries_;
  std::filesystem::path chosen_;
  std::string error_;
};

}  // namespace plushie::designer
