/*
 * fuzz_draco.c - libFuzzer harness for the Draco base-mesh decoder.
 *
 * Probes, sizes a workspace (capped so corrupted counts cannot exhaust
 * memory), decodes, and checks what the decoder promises for any stream it
 * accepts. The workspace is placed at the end of a larger block, so a
 * write past it lands outside the allocation and ASan sees it.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "srmesh.h"

#define WORKSPACE_CAP ((size_t)64 << 20)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    srm_draco_info info;
    srm_draco_mesh mesh;
    size_t need, i;
    uint8_t *block;
    srm_error e = srm_draco_probe(data, size, &info);
    if (e != SRM_OK) return 0;
    need = srm_draco_workspace_size(&info);
    if (need == 0 || need > WORKSPACE_CAP) return 0;
    block = (uint8_t *)malloc(need + 16);
    if (!block) return 0;
    e = srm_draco_decode(data, size, block + 16, need, &mesh);
    if (e == SRM_OK) {
        for (i = 0; i < 3 * (size_t)mesh.info.num_faces; ++i)
            if (mesh.indices[i] >= mesh.info.num_points) abort();
        for (i = 0; i < 3 * (size_t)mesh.info.num_points; ++i)
            if (mesh.positions[i] < 0 || (uint32_t)mesh.positions[i] >> mesh.grid.bits) abort();
    } else if (srm_error_string(e)[0] == '\0') {
        abort();
    }
    free(block);
    return 0;
}
