// propagate: the work buffer and the work lists shared by propagate_init.comp and
// propagate_bricks.comp (layout in shared/stepmap_shared.h, PropagateControl). Before including,
// declare `uint work[]` (binding WORK) and `PropagateControl control` as coherent buffers, and
// `push` as PropagatePush.

uint brickCount() { return push.value.z; }
uint channelCount() { return push.value.w; }
uint maskOffset() { return brickCount() * channelCount(); }
uint listOffset(uint list) { return maskOffset() + 2u * brickCount() + list * brickCount() * channelCount(); }

// Bricks per axis of the grid in the uniform block (the last brick of an axis may overhang).
ivec3 brickDims(ivec3 dims) { return (dims + (STEPMAP_BRICK - 1)) / STEPMAP_BRICK; }

// Put `item` (channel * bricks + brick) on work list `list`; the caller has just set its
// STEPMAP_BRICK_QUEUED bit, and it was clear before. The list's workgroup count is set once the
// round that fills it is over (finishRound in propagate_bricks.comp; propagate_init.comp).
void appendToList(uint list, uint item) {
    uint slot = list == 0u ? atomicAdd(control.list0.w, 1u) : atomicAdd(control.list1.w, 1u);
    work[listOffset(list) + slot] = item;
}

// Workgroups of STEPMAP_WG_BRICKS threads that cover `items` list entries.
uint listWorkgroups(uint items) { return (items + uint(STEPMAP_WG_BRICKS) - 1u) / uint(STEPMAP_WG_BRICKS); }
