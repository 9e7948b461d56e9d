/* The solver's named constants, in one place: numerical tolerances and the sizes that keep its sums
 * deterministic. The limits callers see are in animrad.h (ANIMRAD_MAX_*). §: sections of docs/ALGORITHM.md. */
#ifndef ANIMRAD_CONSTANTS_H
#define ANIMRAD_CONSTANTS_H

#define ANIMRAD_PI 3.14159265358979323846

/* Patches summed together in the residual reduction: fixed, so sums do not depend on the threads or
 * processes (§13, §13a); small enough to share a scene's work evenly between processes. */
#define REDUCTION_CHUNK 32u
/* Nor more than 1 / REDUCTION_SHARES of the passes' work (patch_work): a moving mesh's receivers,
 * traced in every frame, are then spread over chunks, so processes can share them (§13a). */
#define REDUCTION_SHARES 256u
/* Loops over fewer items run on the calling thread: waking the team costs more than they take
 * (and on a busy machine spinning workers slow everything down). Results do not depend on it. */
#define PARALLEL_MINIMUM 1024u
/* Patches are no wider than this fraction of the scene's diagonal (§4). */
#define PATCH_MAX_EXTENT 0.5
/* A curved cluster's faces face within acos(CLUSTER_CONE) of its seed's normal (§4): a box's sides,
 * at right angles, stay apart. */
#define CLUSTER_CONE 0.5
/* Receivers sit this fraction of the way from their vertex towards the centroid of their corners'
 * triangles: a vertex on a wall's edge would otherwise lie in the plane of the adjacent wall and
 * see it edge-on (form factor 0), losing the light of every corner of a room (§2). */
#define RECEIVER_INSET 1e-4
/* Where a surface passes through a vertex, its corners on either side get receivers this fraction
 * of the way in: far more than the ray offset, so each is clearly on its side (§3). */
#define SEPARATED_INSET 1e-2
/* Ray ends leave their surface by this fraction of the local patch size (plus float rounding of
 * the coordinates), so no ray hits the face it starts or ends on, at any scene scale (§8). */
#define RAY_OFFSET 1e-4
/* Faces closer to a face shooter than NEAR_FIELD times their radius integrate what they take from
 * it on FINE_SPLIT^2 sub-triangles of each triangle; farther, a rule exact for quadratics (the
 * corners' values and one at each triangle's centroid) is as accurate (§9). */
#define NEAR_FIELD 8.0
#define FINE_SPLIT 3
/* A face that a light's hard shadow edge crosses takes its light on LIGHT_EDGE_SPLIT^2 sub-triangles
 * of each triangle, a shadow ray each: the edge is placed within a twelfth of the triangle. */
#define LIGHT_EDGE_SPLIT 6
/* A face's open share is measured at the centroids of CONTACT_SPLIT^2 sub-triangles of each
 * triangle (one packet of rays); a point under a surface closer than CONTACT_GAP times the square
 * root of its face's area counts as covered, as one inside a closed mesh does (§9a). */
#define CONTACT_SPLIT 4
#define CONTACT_GAP 0.02
/* A face is split into sub-faces (§9b) where a surface hangs off part of it farther than the contact
 * gap and nearer than GAP_SPLIT times the square root of its area, and not off the rest: into
 * ceil(size / gap) (at least 2, at most GAP_SPLIT_MAX) rows of sub-triangles a triangle. */
#define GAP_SPLIT 0.5
#define GAP_SPLIT_MAX 4
/* The sub-triangles are at most this share of the scene's triangles, the narrowest gaps first. */
#define GAP_SPLIT_SHARE 1.0
/* Corner normals closer than this (after normalisation) share a receiver (§2). */
#define NORMAL_TOLERANCE 1e-5
/* The residual reduction's sums per mesh: unshot power, unshot radiance * area (3) and the power
 * the shot gave (§10, §11). */
#define PARTIAL_SUMS 5u
/* A mesh is held to its own light (§11) down to this share of its part's light per area: a part
 * dimmer still (the inside of a closed head seen through its eyes) is held to that share. */
#define DIM_SHARE 0.01

#endif
