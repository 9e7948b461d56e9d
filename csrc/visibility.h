/* Visibility between points for every frame at once, on Embree 3 (visibility.c). */
#ifndef ANIMRAD_VISIBILITY_H
#define ANIMRAD_VISIBILITY_H

#include <stdbool.h>
#include <stdint.h>

#include "internal.h"

/* Rays traced together: one receiver to up to this many samples of one shooter. */
#define VISIBILITY_PACKET 16

typedef struct visibility visibility;

/* Per-thread state of visibility queries: frame masks of the rays in flight and counters. */
typedef struct visibility_query {
    uint32_t mask_words; /* 64-bit words per frame mask */
    uint64_t *masks;     /* VISIBILITY_PACKET masks */
    uint64_t rays;
    uint64_t dynamic_rays;  /* rays that got past the static scene into a scene with dynamic geometry */
    uint64_t frame_queries; /* rays times frames queried in a frame's scene */
    /* Of those, the hits: one per ray and frame that dynamic geometry blocks (the experimental
     * stats' filter_calls, named after the mask filter that frame scenes replaced). */
    uint64_t filter_calls;
} visibility_query;

/* Builds the Embree device, the static scene (every static mesh) and one scene per frame with that
 * frame's copy of every other mesh present in it, all traced with plain occlusion queries, from
 * mesh_count meshes over frame_count frames. threads limits Embree's build
 * threads (0: all). On failure writes a message to error (error_size bytes) and returns a code;
 * *out is then NULL. */
animrad_result visibility_build(const mesh *meshes, uint32_t mesh_count, uint32_t frame_count, uint32_t threads,
                                visibility **out, char *error, size_t error_size);
/* NULL-safe. */
void visibility_destroy(visibility *v);

/* Rays are traced in coordinates centred on the scene's bounding box, so a scene far from the world
 * origin keeps float's precision in the small offsets that start rays off their surfaces. Converts
 * a world point to them. */
void visibility_local_point(const visibility *v, const double x[3], float out[3]);

/* The distance by which a ray end at point x leaves a patch of the given area: a fraction of its
 * size plus float rounding of x in the ray tracer's coordinates, so no ray hits the face it starts
 * or ends on, at any scene scale (docs/ALGORITHM.md §8). */
double visibility_ray_offset(const visibility *v, const double x[3], double area);

/* The scene's bounding box over every frame, as built (zero for a scene without vertices). */
void visibility_bounds(const visibility *v, double lo[3], double hi[3]);

/* The scene of visibility_next_hit: the static meshes, or a frame's copies of the moving ones. */
#define VISIBILITY_STATIC UINT32_MAX

/* The nearest surface farther than `after` along the ray from origin in the unit direction, in the
 * static scene (frame VISIBILITY_STATIC) or in frame's scene of moving meshes: true with the index
 * of its mesh in the meshes given to visibility_build, its distance and whether the ray meets the
 * side its triangle's winding turns away (the back); false when there is none. */
bool visibility_next_hit(const visibility *v, uint32_t frame, const float origin[3], const float direction[3],
                         float after, uint32_t *mesh_index, float *distance, bool *back);

/* A ray's first surface (visibility_first_hits). */
typedef struct visibility_hit {
    bool found;
    bool back;        /* the ray meets the side its triangle's winding turns away */
    uint32_t mesh;    /* index in the meshes given to visibility_build */
    float distance;
} visibility_hit;

/* The first surfaces of count (1..VISIBILITY_PACKET) rays from origins along one unit direction,
 * traced together, in the static scene or frame's scene of moving meshes (as visibility_next_hit). */
void visibility_first_hits(const visibility *v, uint32_t frame, const float (*origins)[3], const float direction[3],
                           uint32_t count, visibility_hit *hits);

/* The box around frame's moving meshes (padded, world coordinates; VISIBILITY_STATIC: around every
 * frame's): false when none is there. */
bool visibility_frame_box(const visibility *v, uint32_t frame, double lo[3], double hi[3]);

animrad_result visibility_query_init(visibility_query *q, uint32_t frame_count);
void visibility_query_free(visibility_query *q);

/* Traces count (1..VISIBILITY_PACKET) segments from origin to targets[i] (both already offset off
 * their surfaces) in the frames set in frames (mask_words words). On return q->masks holds for ray
 * i (at i * mask_words) the frames in which nothing blocks it. Static geometry blocks every frame
 * and is tested once; dynamic geometry only the frames in which it is there. */
void visibility_trace(const visibility *v, visibility_query *q, const float origin[3], const float (*targets)[3],
                      uint32_t count, const uint64_t *frames);

#endif
