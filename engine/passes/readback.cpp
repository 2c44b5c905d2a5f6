#include "passes/readback.h"

namespace stepmap::passes {

graph::PassId addReadbackPass(PassGraph& graph) {
    return graph
        .addPass("readback",
                 [](RecordContext& r) {
                     const gpu::Image& colour = r.image(Res::colour);
                     VkBufferImageCopy region{};
                     region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                     region.imageExtent = {colour.extent.width, colour.extent.height, 1};
                     vkCmdCopyImageToBuffer(r.cmd(), colour.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                            r.buffer(Res::readback).buffer, 1, &region);
                 })
        .read(Res::colour, Usage::TransferSrc)
        .write(Res::readback, Usage::TransferDst)
        .alwaysRun();
}

} // namespace stepmap::passes
