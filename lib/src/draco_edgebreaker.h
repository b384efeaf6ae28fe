/*
 * draco_edgebreaker.h - connectivity of Draco's edgebreaker method, standard
 * and valence traversals (spec/base-mesh.md, section 9).
 */
#ifndef SRM_DRACO_EDGEBREAKER_H
#define SRM_DRACO_EDGEBREAKER_H

#include "arena.h"
#include "draco_corners.h"
#include "reader.h"

enum {
    SRM_EB_TRAVERSAL_STANDARD = 0,
    SRM_EB_TRAVERSAL_PREDICTIVE = 1, /* deprecated, outside the profile */
    SRM_EB_TRAVERSAL_VALENCE = 2
};

/* Reads the traversal byte, the counts and the number of topology splits
 * (9.2) into info; the reader is left on the first split event. */
srm_error srm_eb_read_counts(srm_rd *r, srm_draco_info *info);

/* Most vertices the decoder may create for these counts. */
uint32_t srm_eb_max_vertices(const srm_draco_info *info);

/* Workspace for srm_eb_decode_connectivity, the corner table included (not
 * the output indices). */
size_t srm_eb_connectivity_workspace_size(const srm_draco_info *info);

/* Decodes the rest of the connectivity (9.3 to 9.6) after
 * srm_eb_read_counts. ct->c2v must hold 3 * num_faces entries (they become
 * the face indices); opp and vc are taken from ws and stay there. On success
 * every corner maps to a vertex below info->num_points, which is set. */
srm_error srm_eb_decode_connectivity(srm_rd *r, srm_draco_info *info, srm_corners *ct,
                                     srm_arena *ws);

#endif
