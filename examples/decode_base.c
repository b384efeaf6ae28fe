/*
 * decode_base.c - the smallest useful client of srmesh.h: decode a Draco
 * base-mesh stream and write it as OBJ.
 *
 *   decode_base IN.drc [OUT.obj]
 *
 * The pattern is the one every srmesh decoder follows: probe the header,
 * ask for the workspace size, hand over that much memory, decode.
 */
#include <stdio.h>
#include <stdlib.h>

#include "srmesh.h"

int main(int argc, char **argv)
{
    FILE *f;
    unsigned char *src = NULL;
    void *ws = NULL;
    long n;
    size_t i, wsize;
    float *xyz = NULL;
    srm_draco_info info;
    srm_draco_mesh mesh;
    srm_error err;
    int rc = 1;

    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s IN.drc [OUT.obj]\n", argv[0]);
        return 2;
    }
    f = fopen(argv[1], "rb");
    if (!f || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 1;
    }
    src = (unsigned char *)malloc(n ? (size_t)n : 1);
    if (!src || fread(src, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        goto done;
    }

    /* 1. Probe: header and counts, enough to size the workspace. */
    err = srm_draco_probe(src, (size_t)n, &info);
    if (err != SRM_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], srm_error_string(err));
        goto done;
    }
    /* 2. The workspace: one block, any alignment. */
    wsize = srm_draco_workspace_size(&info);
    ws = wsize ? malloc(wsize) : NULL;
    if (!ws) {
        fprintf(stderr, "%s: mesh too large for this machine\n", argv[1]);
        goto done;
    }
    /* 3. Decode. Output arrays point into the workspace. */
    err = srm_draco_decode(src, (size_t)n, ws, wsize, &mesh);
    if (err != SRM_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], srm_error_string(err));
        goto done;
    }
    printf("%u faces, %u vertices, %u-bit grid, workspace %lu bytes\n", mesh.info.num_faces,
           mesh.info.num_points, mesh.grid.bits, (unsigned long)wsize);

    if (argc == 3) {
        FILE *o = fopen(argv[2], "w");
        xyz = (float *)malloc(3 * sizeof(float) * (mesh.info.num_points ? mesh.info.num_points : 1));
        if (!o || !xyz) {
            fprintf(stderr, "cannot write %s\n", argv[2]);
            if (o) fclose(o);
            goto done;
        }
        srm_grid_to_float(&mesh.grid, mesh.positions, mesh.info.num_points, xyz);
        for (i = 0; i < mesh.info.num_points; ++i)
            fprintf(o, "v %.9g %.9g %.9g\n", xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        for (i = 0; i < mesh.info.num_faces; ++i)
            fprintf(o, "f %u %u %u\n", mesh.indices[3 * i] + 1, mesh.indices[3 * i + 1] + 1,
                    mesh.indices[3 * i + 2] + 1);
        if (fclose(o) != 0) {
            fprintf(stderr, "cannot write %s\n", argv[2]);
            goto done;
        }
    }
    rc = 0;
done:
    if (f) fclose(f);
    free(xyz);
    free(ws);
    free(src);
    return rc;
}
