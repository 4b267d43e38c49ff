// The shader hot-reload workflow: the include graph without a device, and `manylight watch` run as the
// user runs it (a background process over a copy of the shader tree, edited by rename like an editor
// saves), observed through its output file and its terminal lines, polling with time bounds.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <memory>
#include <thread>

#include "render/image.h"
#include "gpu/shader_includes.h"
#include "test_support.h"

extern char** environ;

namespace manylight::test {
namespace {
namespace fs = std::filesystem;

void writeFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// As an editor saves: the new text into a temporary file beside it, renamed over the original.
void saveByRename(const fs::path& path, const std::string& text) {
  fs::path temporary = path.string() + ".swp";
  writeFile(temporary, text);
  fs::rename(temporary, path);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(ShaderIncludes, HeadersMapToExactlyThePassesThatIncludeThem) {
  const fs::path dir = tempDir("shader-includes");
  writeFile(dir / "lib/base.glsl", "// no includes\n");
  writeFile(dir / "lib/mid.glsl", "#include \"base.glsl\"\n");  // beside it
  writeFile(dir / "p/a.comp", "#version 460\n#include \"lib/mid.glsl\"\n");  // from the folder's root
  writeFile(dir / "p/local.glsl", "#ifndef L\n#define L\n  #  include \"lib/base.glsl\"\n#endif\n");
  writeFile(dir / "p/b.comp", "#include \"local.glsl\"\n#include \"local.glsl\"\n");  // beside it, twice
  writeFile(dir / "q/c.comp", "#include \"../p/local.glsl\"\n#include \"missing.glsl\"\n");
  writeFile(dir / "d.comp", "void main() {}\n");
  ShaderIncludeGraph graph = scanShaderFolder(dir);
  using Set = std::set<std::string>;
  EXPECT_EQ(graph.filesOfPass.size(), 4u);
  EXPECT_EQ(passesReading(graph, dir / "lib/base.glsl"), (Set{"a", "b", "c"}));
  EXPECT_EQ(passesReading(graph, dir / "lib/mid.glsl"), (Set{"a"}));
  EXPECT_EQ(passesReading(graph, dir / "p/local.glsl"), (Set{"b", "c"}));
  EXPECT_EQ(passesReading(graph, dir / "q/../p/b.comp"), (Set{"b"}));
  EXPECT_EQ(passesReading(graph, dir / "d.comp"), (Set{"d"}));
  EXPECT_TRUE(passesReading(graph, dir / "lib/other.glsl").empty());

  // The real tree: the spherical lights' header reaches the two gathers and its probe, not the path tracer.
  ShaderIncludeGraph real = scanShaderFolder(fs::path(MANYLIGHT_SOURCE_DIR) / "shaders");
  Set vsl = passesReading(real, fs::path(MANYLIGHT_SOURCE_DIR) / "shaders/many_light/vsl.glsl");
  for (const char* pass : {"gather_vpls", "gather_rows", "vsl_probe"}) EXPECT_TRUE(vsl.count(pass)) << pass;
  EXPECT_FALSE(vsl.count("trace_paths"));
  EXPECT_EQ(passesReading(real, fs::path(MANYLIGHT_SOURCE_DIR) / "shaders/lib/resolve_image.comp"), (Set{"resolve_image"}));
}

// `manylight watch` in the background, its stdout and stderr in a file.
class WatchProcess {
 public:
  WatchProcess(const std::vector<std::string>& args, const fs::path& log) : log_(log) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~WatchProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  std::string log() const { return readFile(log_); }
  size_t count(const std::string& text) const {
    std::string l = log();
    size_t n = 0;
    for (size_t at = l.find(text); at != std::string::npos; at = l.find(text, at + 1)) ++n;
    return n;
  }
  // Polls (every 50 ms, at most `seconds`) until the log holds `text` `times` times.
  bool waitFor(const std::string& text, size_t times, double seconds) const {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (count(text) >= times) return true;
      if (exited()) return count(text) >= times;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  // Ctrl-C, and the exit status it ends with (-1: still running after `seconds`).
  int interrupt(double seconds) {
    kill(pid_, SIGINT);
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

 private:
  bool exited() const { return waitpid(pid_, nullptr, WNOHANG) == pid_; }
  fs::path log_;
  pid_t pid_ = -1;
};

double meanOf(const fs::path& exr) { return imageMean(readExr(exr.string())); }

// `watch` on the Cornell box over a fresh copy of the shader tree in tempDir(name), validation on.
struct WatchRun {
  fs::path dir, shaders, out;
  std::unique_ptr<WatchProcess> process;
};

WatchRun startWatch(const std::string& name, const std::vector<std::string>& renderOptions) {
  WatchRun run;
  run.dir = tempDir(name);
  run.shaders = run.dir / "shaders";
  run.out = run.dir / "out.exr";
  fs::copy(fs::path(MANYLIGHT_SOURCE_DIR) / "shaders", run.shaders, fs::copy_options::recursive);
  std::vector<std::string> args = {MANYLIGHT_BINARY, "watch", kCornell, "-o", run.out.string(), "--shader-dir",
                                   run.shaders.string(), "--validate"};
  args.insert(args.end(), renderOptions.begin(), renderOptions.end());
  run.process = std::make_unique<WatchProcess>(args, run.dir / "watch.log");
  return run;
}

// The workflow of the issue: an edit that must change the image, a header edit that rebuilds exactly the
// loaded passes including it, a shader the host no longer matches and a broken one, each reported while
// the last image stays, the fix, and Ctrl-C.
TEST(Watch, ReloadsEditedShadersKeepsTheLastGoodImageOnAnErrorAndStopsCleanly) {
  WatchRun run = startWatch("watch-workflow", {"--method", "pt", "--spp", "2", "--width", "16", "--height", "16"});
  WatchProcess& watch = *run.process;
  const fs::path shaders = run.shaders, out = run.out;
  ASSERT_TRUE(watch.started());
  ASSERT_TRUE(watch.waitFor("watch: first render", 1, 240)) << watch.log();
  const double before = meanOf(out);
  ASSERT_GT(before, 0.0);

  // 1. The output pass writes twice the mean: the image doubles.
  const fs::path resolve = shaders / "lib/resolve_image.comp";
  const std::string original = readFile(resolve);
  const std::string doubled = replaced(original, "sum.rgb / sum.w", "2.0 * sum.rgb / sum.w");
  saveByRename(resolve, doubled);
  ASSERT_TRUE(watch.waitFor("watch: recompiled resolve_image:", 1, 120)) << watch.log();
  EXPECT_NEAR(meanOf(out) / before, 2.0, 1e-4);

  // 2. A header only the path tracer's pass includes (of the two this render uses): that one rebuilt.
  const fs::path header = shaders / "lib/integrator.glsl";
  saveByRename(header, readFile(header) + "// touched\n");
  ASSERT_TRUE(watch.waitFor("watch: recompiled trace_paths:", 1, 120)) << watch.log();

  // 3. A shader that compiles but whose push constants the host does not pass: reported, its previous
  // SPIR-V restored, the image left as it was.
  const auto lastWrite = fs::last_write_time(out);
  saveByRename(resolve, replaced(doubled, "{ ResolvePush pc; }", "{ ResolvePush pc; uint extra; }"));
  ASSERT_TRUE(watch.waitFor("the shader and the host's struct disagree", 1, 120)) << watch.log();
  EXPECT_EQ(fs::last_write_time(out), lastWrite);

  // 4. A broken shader: the error names the file and line, and the image stays as it was.
  saveByRename(resolve, replaced(doubled, "void main() {", "void main() {\n  this is not glsl;"));
  ASSERT_TRUE(watch.waitFor("does not compile", 1, 120)) << watch.log();
  const std::string errorLine = std::regex_replace(watch.log(), std::regex("[\\s\\S]*does not compile"), "");
  EXPECT_NE(errorLine.find("resolve_image.comp:" + std::to_string(11)), std::string::npos) << errorLine;
  EXPECT_EQ(fs::last_write_time(out), lastWrite);
  EXPECT_NEAR(meanOf(out) / before, 2.0, 1e-4);

  // 5. Fixed (back to the original): rendering resumes, the image as at the start.
  saveByRename(resolve, original);
  ASSERT_TRUE(watch.waitFor("watch: recompiled resolve_image:", 2, 120)) << watch.log();
  EXPECT_NEAR(meanOf(out) / before, 1.0, 1e-4);

  // 6. Ctrl-C: a clean exit, no validation error (exit 4 otherwise).
  EXPECT_EQ(watch.interrupt(30), 0) << watch.log();
  EXPECT_NE(watch.log().find("watch: stopped"), std::string::npos);
}

// A change during a render abandons it at its next submission (the path tracer submits every few
// samples), and so does Ctrl-C: neither waits for thousands of samples to finish.
TEST(Watch, AChangeOrCtrlCAbandonsTheRenderInProgress) {
  // About a minute of samples on lavapipe: far longer than the test waits.
  WatchRun run = startWatch("watch-abandon", {"--method", "pt", "--spp", "65536", "--width", "32", "--height", "32"});
  WatchProcess& watch = *run.process;
  const fs::path shaders = run.shaders, out = run.out;
  ASSERT_TRUE(watch.started());
  ASSERT_TRUE(watch.waitFor("watch: watching", 1, 60)) << watch.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the first render
  const fs::path resolve = shaders / "lib/resolve_image.comp";
  saveByRename(resolve, readFile(resolve) + "// touched\n");
  ASSERT_TRUE(watch.waitFor("abandoned", 1, 60)) << watch.log();
  EXPECT_EQ(watch.count("watch: first render:"), 0u) << watch.log();
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(watch.interrupt(30), 0) << watch.log();  // the second render, abandoned by Ctrl-C
  EXPECT_NE(watch.log().find("watch: stopped"), std::string::npos);
}

}  // namespace
}  // namespace manylight::test
