// The shader-source seam of the pipeline library: passes compiled at run time from a shader folder
// render what the embedded SPIR-V renders; a shader that does not compile, or whose push constants do
// not match the host's struct, is a ShaderError (not an abort); reload() takes edited sources.
#include <filesystem>
#include <fstream>

#include "scene/gltf_loader.h"
#include "scene/gpu_scene.h"
#include "render/pt/path_tracer.h"
#include "test_support.h"

namespace manylight::test {
namespace {

namespace fs = std::filesystem;

class ShaderSourceTest : public GpuTest {
 protected:
  // A copy of shaders/ this test may edit.
  std::string copyOfShaders(const std::string& name) {
    std::string dir = tempDir(name) + "/shaders";
    fs::copy(std::string(MANYLIGHT_SOURCE_DIR) + "/shaders", dir, fs::copy_options::recursive);
    return dir;
  }
  static void replaceInFile(const std::string& path, const std::string& from, const std::string& to) {
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from << " not in " << path;
    text.replace(at, from.size(), to);
    std::ofstream(path) << text;
  }
  Image render(PipelineLibrary& library) {
    PathTracerPlan settings;
    settings.samplesPerPixel = 2;
    GpuScene scene = uploadScene(context(), loadGltf(kCornell));
    settings.width = 16;
    settings.height = 16;
    RenderOutput out = renderPathTraced(context(), library, scene, settings);
    destroyGpuScene(context(), scene);
    return out.image;
  }
};

TEST_F(ShaderSourceTest, AShaderFolderRendersWhatTheEmbeddedSpirvRenders) {
  PipelineLibrary folder(context(), folderShaderSource(copyOfShaders("shader-source-same")));
  Image fromFolder = render(folder), embedded = render(pipelines());
  ASSERT_EQ(fromFolder.pixels.size(), embedded.pixels.size());
  EXPECT_EQ(0, memcmp(fromFolder.pixels.data(), embedded.pixels.data(), embedded.pixels.size() * sizeof(glm::vec4)));
  EXPECT_NE(folder.source().describe(), "embedded");
}

TEST_F(ShaderSourceTest, ACompileErrorNamesTheFileAndLine) {
  std::string dir = copyOfShaders("shader-source-syntax");
  replaceInFile(dir + "/lib/resolve_image.comp", "void main() {", "void main() { not glsl;");
  PipelineLibrary folder(context(), folderShaderSource(dir));
  try {
    folder.get("resolve_image");
    ADD_FAILURE() << "a shader with a syntax error compiled";
  } catch (const ShaderError& e) {
    EXPECT_NE(std::string(e.what()).find("resolve_image.comp does not compile"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("resolve_image.comp:"), std::string::npos) << "no line: " << e.what();
  }
  EXPECT_THROW(folder.get("no_such_pass"), ShaderError);
}

TEST_F(ShaderSourceTest, APushConstantMismatchIsAReportedError) {
  std::string dir = copyOfShaders("shader-source-push");
  replaceInFile(dir + "/lib/resolve_image.comp", "{ ResolvePush pc; }", "{ ResolvePush pc; uint extra; }");
  PipelineLibrary folder(context(), folderShaderSource(dir));
  const uint64_t allocatedBefore = context().memory.current;
  try {
    render(folder);
    ADD_FAILURE() << "a 36-byte push block was fed 32 bytes";
  } catch (const ShaderError& e) {
    EXPECT_NE(std::string(e.what()).find("declares 36 bytes of push constants, the host passes 32"), std::string::npos)
        << e.what();
  }
  // The render threw with its accumulation, counters and scene allocated: all of it released (RAII).
  EXPECT_EQ(context().memory.current, allocatedBefore);
}

// The seam hot reload needs: edit a pass, reload, and the next render uses the edited pass.
TEST_F(ShaderSourceTest, ReloadTakesTheEditedSource) {
  std::string dir = copyOfShaders("shader-source-reload");
  PipelineLibrary folder(context(), folderShaderSource(dir));
  Image before = render(folder);
  EXPECT_EQ(folder.get("resolve_image").generation, 0u);
  replaceInFile(dir + "/lib/resolve_image.comp", "sum.rgb / sum.w", "2.0 * sum.rgb / sum.w");
  folder.reload();
  Image after = render(folder);
  EXPECT_EQ(folder.get("resolve_image").generation, 1u);
  EXPECT_NEAR(imageMean(after), 2 * imageMean(before), 1e-5 * imageMean(before));
}

}  // namespace
}  // namespace manylight::test
