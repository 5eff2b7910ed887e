#include "frontends/designer/file_browser.hpp"

#include <algorithm>
#include <cctype>

namespace plushie::designer {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with_ci(const std::string& name, const std::string& ext) {
  return ext.empty() || (name.size() >= ext.size() && lower(name.substr(name.size() - ext.size())) == lower(ext));
}

}  // namespace

bool FileBrowser::open(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path abs = fs::absolute(folder, ec);
  if (ec) abs = folder;
  abs = abs.lexically_normal();
  if (abs.has_relative_path() && abs.filename().empty()) abs = abs.parent_path();  // "dir/" -> "dir"
  std::vector<Entry> found;
  bool truncated = false;
  fs::directory_iterator it(abs, fs::directory_options::skip_permission_denied, ec);
  if (ec) {
    error_ = abs.string() + ": cannot read the folder (" + ec.message() + ")";
    return false;
  }
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    if (name.empty() || (!show_hidden && name[0] == '.')) continue;
    std::error_code kind_ec;
    const bool is_folder = it->is_directory(kind_ec);
    if (!is_folder && !ends_with_ci(name, extension)) continue;
    if (found.size() >= max_entries) {
      truncated = true;
      break;
    }
    found.push_back({name, is_folder});
  }
  if (ec) {
    error_ = abs.string() + ": cannot read the folder (" + ec.message() + ")";
    return false;
  }
  std::sort(found.begin(), found.end(), [](const Entry& a, const Entry& b) {
    if (a.folder != b.folder) return a.folder;
    const std::string la = lower(a.name), lb = lower(b.name);
    return la != lb ? la < lb : a.name < b.name;
  });
  folder_ = abs;
  entries_ = std::move(found);
  error_ = truncated ? "only the first " + std::to_string(max_entries) + " entries are listed" : "";
  return true;
}

bool FileBrowser::up() {
  if (!folder_.has_parent_path() || folder_.parent_path() == folder_) return false;
  return open(folder_.parent_path());
}

bool FileBrowser::pick(const std::string& name) {
  if (name == "..") {
    up();
    return false;
  }
  if (name.empty() || name == "." || name.find('/') != std::string::npos || name.find('\0') != std::string::npos) {
    error_ = name.empty() ? "type or pick a file name" : "\"" + name + "\" is not a file name in this folder";
    return false;
  }
  const std::filesystem::path p = folder_ / name;
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) {
    open(p);
    return false;
  }
  chosen_ = p;
  error_.clear();
  return true;
}

}  // namespace plushie::designer
