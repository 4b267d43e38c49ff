#include "render/render_common.h"

#include "render/passes.h"

#include <cctype>
#include <cstring>
#include <map>

namespace manylight {

CounterBuffer::CounterBuffer(VulkanContext& ctx, PassRunner& runner)
    : buffer_(createHostBuffer(ctx, sizeof(gpu::RenderCounters), "render counters")), runner_(runner) {
  runner.setAfterWait([this] { drain(); });
}

void CounterBuffer::drain() {
  gpu::RenderCounters c;
  memcpy(&c, buffer_.mapped, sizeof(c));
  memset(buffer_.mapped, 0, sizeof(c));
#define MANYLIGHT_COUNTER_ADD(type, name, group) totals_.name += c.name;
  MANYLIGHT_RENDER_COUNTERS(MANYLIGHT_COUNTER_ADD)
#undef MANYLIGHT_COUNTER_ADD
  // Counted work (a counting run, one pass a batch) belongs to the pass of the batch.
  const double flops = double(c.countedFlopsHigh) * 4294967296.0 + double(c.countedFlopsLow);
  if (flops > 0)
    if (PassTiming* pass = runner_.lastBatchPass()) pass->countedFlops += flops;
}

namespace {

std::string snakeCase(const char* camel) {
  std::string out;
  for (const char* c = camel; *c; ++c) {
    if (isupper(uint8_t(*c))) out += '_';
    out += char(tolower(uint8_t(*c)));
  }
  return out;
}

}  // namespace

nlohmann::json countersJson(const CounterTotals& totals) {
  nlohmann::json groups = nlohmann::json::object();
  std::map<std::string, bool> touched;
#define MANYLIGHT_COUNTER_JSON(type, name, group)             \
  groups[#group][snakeCase(#name)] = totals.name;             \
  touched[#group] = touched[#group] || totals.name != 0;
  MANYLIGHT_RENDER_COUNTERS(MANYLIGHT_COUNTER_JSON)
#undef MANYLIGHT_COUNTER_JSON
  for (const auto& [group, used] : touched)
    if (!used && group != "render") groups.erase(group);
  return groups;
}

Image resolveImage(VulkanContext& ctx, PipelineLibrary& pipelines, PassRunner& runner, Buffer& accumulation,
                   const Buffer* secondary, float secondaryScale, uint32_t width, uint32_t height) {
  const uint32_t pixelCount = width * height;
  const Pipeline& resolve = pipelines.get(passShader(Pass::ResolveImage));
  // In place: each invocation reads its pixel's sums and then writes its mean there, so a frame needs no
  // second buffer of its size (which, allocated after the render, could fail after all the work).
  runner.run(passName(Pass::ResolveImage), [&](VkCommandBuffer cmd) {
    forEachPixelRange(pixelCount, [&](uint32_t first, uint32_t count) {
      const VkDeviceAddress offset = VkDeviceAddress(first) * sizeof(glm::vec4);  // every buffer is a vec4 per pixel
      dispatch(cmd, resolve, count,
               gpu::ResolvePush{accumulation.address + offset, secondary ? secondary->address + offset : 0,
                                accumulation.address + offset, count, secondaryScale});
    });
  });
  Image out;
  out.width = width;
  out.height = height;
  out.pixels = downloadAll<glm::vec4>(ctx, accumulation, pixelCount);
  return out;
}

}  // namespace manylight
