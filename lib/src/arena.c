/* arena.c - stack allocation inside the caller's workspace (see arena.h). */
#include "arena.h"

srm_error srm_arena_init(srm_arena *a, void *mem, size_t size)
{
    uintptr_t p = (uintptr_t)mem;
    size_t pad = (size_t)((SRM_ALIGN - (p % SRM_ALIGN)) % SRM_ALIGN);
    a->base = 0;
    a->size = 0;
    a->used = 0;
    if (!mem) return SRM_E_INVALID_ARGUMENT;
    if (size < pad) return SRM_E_WORKSPACE_TOO_SMALL;
    a->base = (uint8_t *)mem + pad;
    a->size = size - pad;
    return SRM_OK;
}

void *srm_arena_alloc(srm_arena *a, size_t n)
{
    size_t r = n + (SRM_ALIGN - 1);
    void *p;
    if (r < n) return 0;
    r -= r % SRM_ALIGN;
    if (a->size - a->used < r) return 0;
    p = a->base + a->used;
    a->used += r;
    return p;
}

size_t srm_arena_mark(const srm_arena *a) { return a->used; }

void srm_arena_reset(srm_arena *a, size_t mark)
{
    if (mark <= a->used) a->used = mark;
}

size_t srm_ws_array(size_t count, size_t elem_size)
{
    size_t n;
    if (elem_size != 0 && count > ((size_t)-1 - SRM_ALIGN) / elem_size) return 0;
    n = count * elem_size + (SRM_ALIGN - 1);
    n -= n % SRM_ALIGN;
    return n == 0 ? SRM_ALIGN : n;
}

size_t srm_ws_add(size_t a, size_t b)
{
    if (a == 0 || b == 0) return 0;
    if (a > (size_t)-1 - b) return 0;
    return a + b;
}
