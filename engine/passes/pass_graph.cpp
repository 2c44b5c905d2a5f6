#include "passes/pass_graph.h"

namespace stepmap::passes {

const gpu::Buffer& RecordContext::buffer(Res r) {
    pass_.use(graphId(r));
    return resources_.buffer(r);
}

VkBufferView RecordContext::texels(Res r) {
    pass_.use(graphId(r));
    return resources_.texels(r);
}

const gpu::Image& RecordContext::image(Res r) {
    pass_.use(graphId(r));
    return resources_.images[size_t(r)];
}

StepDeclaration& StepDeclaration::read(Res r, Usage usage) {
    step_.read(graphId(r), usage);
    return *this;
}

StepDeclaration& StepDeclaration::read(std::initializer_list<Res> resources, Usage usage) {
    for (Res r : resources) step_.read(graphId(r), usage);
    return *this;
}

StepDeclaration& StepDeclaration::write(Res r, Usage usage) {
    step_.write(graphId(r), usage);
    return *this;
}

StepDeclaration& StepDeclaration::write(std::initializer_list<Res> resources, Usage usage) {
    for (Res r : resources) step_.write(graphId(r), usage);
    return *this;
}

PassDeclaration& PassDeclaration::read(Res r, Usage usage) {
    pass_.read(graphId(r), usage);
    return *this;
}

PassDeclaration& PassDeclaration::read(std::initializer_list<Res> resources, Usage usage) {
    for (Res r : resources) pass_.read(graphId(r), usage);
    return *this;
}

PassDeclaration& PassDeclaration::write(Res r, Usage usage) {
    pass_.write(graphId(r), usage);
    return *this;
}

PassDeclaration& PassDeclaration::write(std::initializer_list<Res> resources, Usage usage) {
    for (Res r : resources) pass_.write(graphId(r), usage);
    return *this;
}

PassDeclaration& PassDeclaration::alwaysRun() {
    pass_.alwaysRun();
    return *this;
}

PassDeclaration PassGraph::addPass(std::string name, RecordFn record) {
    const gpu::Context* ctx = &ctx_;
    const FrameResources* resources = &resources_;
    auto adapt = [ctx, resources, record = std::move(record)](graph::PassContext& pc) {
        RecordContext context(pc, *ctx, *resources);
        record(context);
    };
    return PassDeclaration(graph_.addPass(std::move(name), std::move(adapt)));
}

std::vector<gpu::GraphResource> registerFrameResources(graph::FrameGraph& graph, const FrameResources& resources,
                                                       bool cpuPath) {
    std::vector<gpu::GraphResource> vulkan(kResourceCount);
    for (size_t i = 0; i < kResourceCount; ++i) {
        const Res r = Res(i);
        graph::ResourceId id;
        switch (resourceKind(r)) {
        case ResKind::Parameter: id = graph.addParameter(resourceName(r)); break;
        case ResKind::Buffer: id = graph.addBuffer(resourceName(r)); break;
        case ResKind::Image: id = graph.addImage(resourceName(r)); break;
        }
        assert(id == graphId(r)); // the graph was empty: handles follow Res
        vulkan[i].buffer = resources.buffers[i].buffer;
        vulkan[i].image = resources.images[i].image;
        if (resources.imageAspects[i]) vulkan[i].aspect = resources.imageAspects[i];
        const HostAccess host = hostAccess(r);
        if (host == HostAccess::Uploaded) graph.markImported(id, Usage::TransferDst);
        if (host == HostAccess::HostWrites || host == HostAccess::HostWritesAndReads) graph.markImported(id);
        if (host == HostAccess::HostReads || host == HostAccess::HostWritesAndReads) graph.markHostRead(id);
    }
    if (cpuPath) // the CPU reference path uploads the vertex radiance (and the draw mesh's copy) itself
        for (Res r : {Res::vertexRadiance, Res::drawRadiance}) graph.markImported(graphId(r), Usage::TransferDst);
    graph.markOutput(graphId(Res::readback));
    return vulkan;
}

} // namespace stepmap::passes
