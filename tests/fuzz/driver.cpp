// The fuzz targets' main when they are not built with libFuzzer (CMakeLists.txt,
// TALUS_FUZZ_ENGINE=driver):
//
//   fuzz_<name> [--runs N] [--seed S] [--max-len L] [--dict FILE] CORPUS_DIR_OR_FILE...
//
// runs every corpus file as is, then N inputs (default 1000) each a mutation of a corpus input
// (mutate.h), at most L bytes (default 1 MiB). The seed is fixed unless given, so a failure
// repeats. Each input is written to fuzz-<name>-current.input in the working directory before it
// runs: a crash leaves it there, and the message on stderr says which input it was (but for a
// stack overflow on another thread than this one, e.g. the HTTP server's: no handler runs there).
// Ends with a one-line summary, the outcomes counted, and exit 0 when every input passed (a
// failure is a crash: target.h).
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mutate.h"
#include "target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace {

namespace fs = std::filesystem;
using talus::fuzz::Mutator;

constexpr std::uint64_t kDefaultSeed = 20261217;
constexpr std::size_t kDefaultMaxLen = 1u << 20;  // talusd's default --max-body
constexpr int kFatal[] = {SIGILL, SIGABRT, SIGSEGV, SIGBUS, SIGFPE};

struct Options {
  long runs = 1000;
  std::uint64_t seed = kDefaultSeed;
  std::size_t max_len = kDefaultMaxLen;
  std::string dictionary;
  std::vector<std::string> corpus;
};

// What the crash handler prints (formatted before each input: a handler may only write).
char g_crash_note[4096];
struct sigaction g_previous[NSIG];

extern "C" void on_fatal(int sig) {
  (void)!::write(STDERR_FILENO, g_crash_note, std::strlen(g_crash_note));
  ::sigaction(sig, &g_previous[sig], nullptr);  // the sanitizer's report, or the default action
  ::raise(sig);
}

void install_crash_note() {
  static std::vector<char> stack(1 << 16);  // a stack overflow's handler runs on its own stack
  stack_t ss{};
  ss.ss_sp = stack.data();
  ss.ss_size = stack.size();
  ::sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = on_fatal;
  sa.sa_flags = SA_ONSTACK | SA_NODEFER;
  for (int sig : kFatal) ::sigaction(sig, &sa, &g_previous[sig]);
}

// The file that holds the input being run: open for the whole run, rewritten in place (ext4
// flushes a file truncated to zero to the disk when it is closed: 3 ms an input).
class CurrentInput {
 public:
  explicit CurrentInput(const std::string& path) : fd_(::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0) {
      std::perror(path.c_str());
      std::exit(2);
    }
  }
  ~CurrentInput() { ::close(fd_); }
  void write(const std::string& bytes) {
    for (std::size_t at = 0; at < bytes.size();) {
      const ssize_t n = ::pwrite(fd_, bytes.data() + at, bytes.size() - at, off_t(at));
      if (n <= 0) return;  // the input still runs; only its copy is short
      at += std::size_t(n);
    }
    (void)!::ftruncate(fd_, off_t(bytes.size()));
  }

 private:
  int fd_;
};

[[noreturn]] void usage(const char* program, const std::string& why) {
  std::fprintf(stderr, "%s: %s\nusage: %s [--runs N] [--seed S] [--max-len L] [--dict FILE] CORPUS_DIR_OR_FILE...\n",
               program, why.c_str(), program);
  std::exit(2);
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(argv[0], a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--runs") o.runs = std::stol(value());
      else if (a == "--seed") o.seed = std::stoull(value());
      else if (a == "--max-len") o.max_len = std::stoull(value());
      else if (a == "--dict") o.dictionary = value();
      else if (a.rfind("--", 0) == 0) usage(argv[0], "unknown option " + a);
      else o.corpus.push_back(a);
    } catch (const std::logic_error&) {
      usage(argv[0], a + " needs a number");
    }
  }
  if (o.corpus.empty()) usage(argv[0], "no corpus given");
  return o;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Every regular file of the arguments (directories recursively), sorted within each directory.
void read_corpus(const std::vector<std::string>& args, std::vector<std::string>* inputs, std::vector<std::string>* names) {
  for (const std::string& a : args) {
    std::vector<fs::path> files;
    if (fs::is_directory(a)) {
      for (const auto& e : fs::recursive_directory_iterator(a))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
    } else if (fs::is_regular_file(a)) {
      files.push_back(a);
    } else {
      std::fprintf(stderr, "corpus %s: no such file or directory\n", a.c_str());
      std::exit(2);
    }
    for (const fs::path& f : files) {
      inputs->push_back(read_file(f));
      names->push_back(f.string());
    }
  }
}

// fuzz_campaign -> campaign
std::string target_name(const char* argv0) {
  std::string name = fs::path(argv0).filename().string();
  return name.rfind("fuzz_", 0) == 0 ? name.substr(5) : name;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse_options(argc, argv);
  const std::string program = fs::path(argv[0]).filename().string();
  std::vector<std::string> corpus, names;
  read_corpus(o.corpus, &corpus, &names);
  if (corpus.empty()) usage(argv[0], "the corpus has no file");
  std::vector<std::string> dictionary;
  try {
    if (!o.dictionary.empty()) dictionary = talus::fuzz::read_dictionary(o.dictionary);
  } catch (const std::exception& e) {
    usage(argv[0], e.what());
  }
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  const std::string current = fs::absolute("fuzz-" + target_name(argv[0]) + "-current.input").string();
  CurrentInput current_input(current);
  install_crash_note();

  Mutator mutator(o.seed, dictionary);
  const auto started = std::chrono::steady_clock::now();
  const long total = long(corpus.size()) + o.runs;
  for (long i = 0; i < total; ++i) {
    const bool seed = i < long(corpus.size());
    const std::size_t from = seed ? std::size_t(i) : mutator.pick(corpus.size());
    const std::string input = seed ? corpus[from] : mutator.next(corpus, from, o.max_len);
    std::snprintf(g_crash_note, sizeof g_crash_note, "%s: input %ld (%s %s, seed %llu) crashed the target; its bytes are in %s\n",
                  program.c_str(), i, seed ? "the corpus file" : "a mutation of", names[from].c_str(),
                  static_cast<unsigned long long>(o.seed), current.c_str());
    current_input.write(input);
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  std::string outcomes;
  for (const auto& [what, n] : talus::fuzz::counts()) outcomes += (outcomes.empty() ? ": " : ", ") + std::to_string(n) + " " + what;
  std::printf("%s: %ld inputs (%zu from the corpus, %ld mutated, seed %llu), 0 failures, %.1f s%s\n", program.c_str(),
              total, corpus.size(), o.runs, static_cast<unsigned long long>(o.seed), seconds, outcomes.c_str());
  return 0;
}
