// The suite's main: doctest's, plus two rules that make a skipped test visible instead of silent.
//  - A test that the build or the processor cannot run is marked at registration (support/skip.hpp). When
//    ctest runs it by name, the listener below prints "[skipped] NAME: REASON", which the test's
//    SKIP_REGULAR_EXPRESSION (tests/CMakeLists.txt) turns into ctest's "Skipped".
//  - Listing (ctest's discovery) includes the marked tests, so they are registered with ctest at all;
//    and discovery's "--test-case=NAME --list-test-suites" (the labels) takes NAME whole, commas and all.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cctype>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

// The --test-case filter's patterns (split at unescaped commas, as doctest splits them; "*" and "?" are
// wildcards, case ignored); empty: every test.
std::vector<std::string> selected_tests;

bool wildcard_match(const char* pattern, const char* name) {
  if (*pattern == '\0') return *name == '\0';
  if (*pattern == '*') return wildcard_match(pattern + 1, name) || (*name != '\0' && wildcard_match(pattern, name + 1));
  if (*name == '\0') return false;
  const bool same = *pattern == '?' || std::tolower(static_cast<unsigned char>(*pattern)) == std::tolower(static_cast<unsigned char>(*name));
  return same && wildcard_match(pattern + 1, name + 1);
}

bool selected(const char* name) {
  if (selected_tests.empty()) return true;
  for (const std::string& p : selected_tests)
    if (wildcard_match(p.c_str(), name)) return true;
  return false;
}

struct SkipReporter : doctest::IReporter {
  explicit SkipReporter(const doctest::ContextOptions&) {}
  void report_query(const doctest::QueryData&) override {}
  void test_run_start() override {}
  void test_run_end(const doctest::TestRunStats&) override {}
  void test_case_start(const doctest::TestCaseData&) override {}
  void test_case_reenter(const doctest::TestCaseData&) override {}
  void test_case_end(const doctest::CurrentTestCaseStats&) override {}
  void test_case_exception(const doctest::TestCaseException&) override {}
  void subcase_start(const doctest::SubcaseSignature&) override {}
  void subcase_end() override {}
  void log_assert(const doctest::AssertData&) override {}
  void log_message(const doctest::MessageData&) override {}
  // Called for every test the run leaves out; only a marked one that the filter asks for (or every
  // marked one, in a run without a filter) is a skip worth saying.
  void test_case_skipped(const doctest::TestCaseData& tc) override {
    if (!tc.m_skip || !selected(tc.m_name)) return;
    std::printf("[skipped] %s: %s\n", tc.m_name, tc.m_description ? tc.m_description : "marked to skip");
  }
};

REGISTER_LISTENER("skips", 1, SkipReporter);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  static char no_skip[] = "--no-skip";
  bool listing = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--list-test-cases", 0) == 0 || a.rfind("--list-test-suites", 0) == 0 || a == "-ltc" || a == "-lts")
      listing = true;
  }
  std::vector<std::string> escaped;  // kept alive for args
  escaped.reserve(args.size());
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    for (const char* prefix : {"--test-case=", "-tc="}) {
      if (a.rfind(prefix, 0) != 0) continue;
      selected_tests.assign(1, "");
      for (size_t k = std::strlen(prefix); k < a.size(); ++k) {
        if (a[k] == '\\' && k + 1 < a.size()) {  // ctest escapes the commas of a name
          selected_tests.back() += a[++k];
        } else if (a[k] == ',') {
          selected_tests.emplace_back();
        } else {
          selected_tests.back() += a[k];
        }
      }
      if (!listing || a.find(',') == std::string::npos || a.find("\\,") != std::string::npos) continue;
      std::string e = prefix;  // doctest splits a filter at commas; a listed name is one test's, whole
      for (size_t k = std::strlen(prefix); k < a.size(); ++k) e += a[k] == ',' ? std::string("\\,") : std::string(1, a[k]);
      escaped.push_back(e);
      args[i] = escaped.back().data();
    }
  }
  if (listing) args.push_back(no_skip);
  doctest::Context context(static_cast<int>(args.size()), args.data());
  return context.run();
}
