/*
 * draco_internal.h - what the container decoder needs from the Draco
 * profile beyond the public interface.
 */
#ifndef SRM_DRACO_INTERNAL_H
#define SRM_DRACO_INTERNAL_H

#include "../srmesh.h"

/* Workspace that decodes every valid base-mesh stream, of either method,
 * with this many faces and points: the container knows only the counts
 * before it reaches the stream. 0 if it does not fit a size_t. */
size_t srm_draco_workspace_bound(uint32_t num_faces, uint32_t num_points);

#endif
