/*
 * Visibility masks of simultaneous progressive refinement (Müller, Stamminger & Purgathofer's
 * figure 4; docs/ALGORITHM.md §8): a ray between two static points is traced once for all frames with
 * one bit per frame. A hit on static geometry clears every bit, a hit on a dynamic object only the
 * bits of the frames it is in.
 *
 * The static scene holds every static mesh once; a packet of occlusion queries against it removes
 * the rays blocked in every frame. Each frame that has dynamic geometry has its own small scene of
 * that frame's copies of the dynamic meshes, so a survivor is an ordinary occlusion query (first
 * hit ends it) in each of its frames' scenes: no ray meets another frame's copy, and no filter
 * runs. Boxes around each frame's geometry, and around all of them, keep rays that pass far from
 * the moving objects out of Embree altogether.
 */
#include "visibility.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "constants.h"
#include "embree_compat.h"
#include "util.h"

/* A box around geometry, padded (BOX_PADDING) so that a segment the slab test finds outside it
 * cannot hit any of its triangles, whatever the rounding in either test. */
typedef struct box {
    float lo[3], hi[3];
} box;

/* A frame's dynamic geometry: its own scene and box (scene NULL: nothing dynamic in the frame). */
typedef struct frame_scene {
    RTCScene scene;
    box bounds;
    uint32_t *mesh_of; /* geometry ID -> mesh index */
    uint32_t geometries;
} frame_scene;

struct visibility {
    RTCDevice device;
    RTCScene static_scene;
    bool has_static;
    uint32_t *static_mesh; /* the static scene's geometry IDs -> mesh index */
    uint32_t frame_count;
    frame_scene *frames; /* frame_count, NULL without dynamic meshes */
    box dynamic_bounds;  /* around every frame's box */
    double lo[3], hi[3]; /* the scene's bounding box over every frame (zero when it has no vertex) */
    double origin[3];    /* its centre: Embree's coordinates start there */
    char error[512]; /* written by the device's error callback */
};

static void on_embree_error(void *user, enum RTCError code, const char *message)
{
    visibility *v = user;
    if (v->error[0] == '\0')
        snprintf(v->error, sizeof v->error, "Embree error %d: %s", (int)code, message ? message : "");
}

static uint32_t valid_triangle_count(const mesh *m)
{
    uint32_t count = 0;
    for (uint32_t t = 0; t < m->desc.triangle_count; t++)
        count += m->triangle_valid[t];
    return count;
}

/* Whether mesh m is in the ray tracing scenes: it has valid triangles and blocks light. */
static bool occludes(const mesh *m)
{
    return !m->desc.casts_no_shadows && valid_triangle_count(m) > 0;
}

static void box_add(box *b, const float p[3])
{
    for (int a = 0; a < 3; a++) {
        b->lo[a] = fminf(b->lo[a], p[a]);
        b->hi[a] = fmaxf(b->hi[a], p[a]);
    }
}

/* Frame boxes grow by this fraction of the scene's largest extent (see box). */
#define BOX_PADDING 1e-3

static const box empty_box = {{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};

/* Adds one triangle geometry of mesh m (with valid triangles) with frame `frame`'s positions to
 * scene, and its vertices to bounds unless NULL. */
static bool attach_mesh(visibility *v, RTCScene scene, const mesh *m, uint32_t frame, box *bounds)
{
    uint32_t valid_triangles = valid_triangle_count(m);
    RTCGeometry geometry = rtcNewGeometry(v->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geometry)
        return false;
    float *vertices = rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                              3 * sizeof(float), m->desc.vertex_count);
    unsigned *indices = rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                3 * sizeof(unsigned), valid_triangles);
    if (!vertices || !indices) {
        rtcReleaseGeometry(geometry);
        return false;
    }
    const float *positions = mesh_positions(m, frame);
    for (size_t k = 0; k < (size_t)m->desc.vertex_count * 3; k++)
        vertices[k] = (float)(positions[k] - v->origin[k % 3]);
    for (size_t k = 0; bounds && k < m->desc.vertex_count; k++)
        box_add(bounds, vertices + 3 * k);
    size_t next = 0;
    for (uint32_t t = 0; t < m->desc.triangle_count; t++) {
        if (m->triangle_valid[t]) {
            memcpy(indices + 3 * next, m->triangle_vertices + 3 * (size_t)t, 3 * sizeof(unsigned));
            next++;
        }
    }
    rtcSetGeometryMask(geometry, ~0u); /* every ray: Embree 4's default mask is 1, not all bits */
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry); /* the scene holds the reference now */
    return true;
}

static RTCScene new_scene(RTCDevice device)
{
    RTCScene scene = rtcNewScene(device);
    if (scene) {
        /* Robust traversal: no ray slips between two triangles that share an edge (thin walls). */
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    }
    return scene;
}

animrad_result visibility_build(const mesh *meshes, uint32_t mesh_count, uint32_t frame_count, uint32_t threads,
                                visibility **out, char *error, size_t error_size)
{
    *out = NULL;
    visibility *v = calloc(1, sizeof *v);
    if (!v) {
        animrad_format(error, error_size, "out of memory for the ray tracing scenes");
        return ANIMRAD_ERROR_OUT_OF_MEMORY;
    }
    char config[64] = "verbose=0";
    if (threads > 0)
        snprintf(config, sizeof config, "verbose=0,threads=%u", threads);
    v->device = rtcNewDevice(config);
    if (!v->device) {
        animrad_format(error, error_size, "Embree device creation failed (error %d)", (int)rtcGetDeviceError(NULL));
        free(v);
        return ANIMRAD_ERROR_EMBREE;
    }
    rtcSetDeviceErrorFunction(v->device, on_embree_error, v);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < mesh_count; i++) {
        const mesh *m = &meshes[i];
        size_t values = (size_t)m->desc.vertex_count * 3 * (m->desc.positions_per_frame ? frame_count : 1);
        for (size_t k = 0; k < values; k++) {
            lo[k % 3] = fmin(lo[k % 3], m->positions[k]);
            hi[k % 3] = fmax(hi[k % 3], m->positions[k]);
        }
    }
    for (int a = 0; a < 3; a++) {
        v->lo[a] = lo[a] <= hi[a] ? lo[a] : 0;
        v->hi[a] = lo[a] <= hi[a] ? hi[a] : 0;
        v->origin[a] = 0.5 * (v->lo[a] + v->hi[a]);
    }
    v->static_scene = new_scene(v->device);
    bool ok = v->static_scene != NULL;
    v->static_mesh = calloc(mesh_count > 0 ? mesh_count : 1, sizeof *v->static_mesh);
    ok = ok && v->static_mesh != NULL;
    uint32_t static_geometries = 0;
    for (uint32_t i = 0; ok && i < mesh_count; i++) {
        const mesh *m = &meshes[i];
        if (m->info.is_static) {
            if (occludes(m)) {
                ok = attach_mesh(v, v->static_scene, m, 0, NULL);
                v->static_mesh[static_geometries++] = i; /* Embree numbers geometries as attached */
            }
            v->has_static = true;
        } else if (!v->frames) {
            v->frame_count = frame_count;
            v->frames = calloc(frame_count, sizeof *v->frames);
            ok = v->frames != NULL;
        }
    }
    /* The padding is a fraction of the scene's size: far more than float rounding of any ray or
     * vertex in it, far less than the space between most rays and a moving object. */
    double extent = fmax(v->hi[0] - v->lo[0], fmax(v->hi[1] - v->lo[1], v->hi[2] - v->lo[2]));
    float padding = (float)(BOX_PADDING * extent) + FLT_MIN;
    v->dynamic_bounds = empty_box;
    for (uint32_t f = 0; ok && v->frames && f < frame_count; f++) {
        frame_scene *fs = &v->frames[f];
        fs->bounds = empty_box;
        for (uint32_t i = 0; ok && i < mesh_count; i++) {
            const mesh *m = &meshes[i];
            if (m->info.is_static || !mesh_present(m, f) || !occludes(m))
                continue;
            if (!fs->scene) {
                fs->scene = new_scene(v->device);
                fs->mesh_of = calloc(mesh_count, sizeof *fs->mesh_of);
            }
            ok = fs->scene && fs->mesh_of && attach_mesh(v, fs->scene, m, f, &fs->bounds);
            if (ok)
                fs->mesh_of[fs->geometries++] = i; /* Embree numbers geometries as attached */
        }
        if (!ok || !fs->scene)
            continue;
        for (int a = 0; a < 3; a++) {
            fs->bounds.lo[a] -= padding;
            fs->bounds.hi[a] += padding;
        }
        box_add(&v->dynamic_bounds, fs->bounds.lo);
        box_add(&v->dynamic_bounds, fs->bounds.hi);
        rtcCommitScene(fs->scene);
    }
    if (ok)
        rtcCommitScene(v->static_scene);
    if (!ok || v->error[0] != '\0') {
        animrad_format(error, error_size, "building the ray tracing scenes failed: %s",
                          v->error[0] ? v->error : "out of memory");
        visibility_destroy(v);
        return ANIMRAD_ERROR_EMBREE;
    }
    *out = v;
    return ANIMRAD_OK;
}

void visibility_bounds(const visibility *v, double lo[3], double hi[3])
{
    for (int a = 0; a < 3; a++) {
        lo[a] = v->lo[a];
        hi[a] = v->hi[a];
    }
}

void visibility_local_point(const visibility *v, const double x[3], float out[3])
{
    for (int a = 0; a < 3; a++)
        out[a] = (float)(x[a] - v->origin[a]);
}

double visibility_ray_offset(const visibility *v, const double x[3], double area)
{
    float local[3];
    visibility_local_point(v, x, local);
    double magnitude = fmax(fabsf(local[0]), fmax(fabsf(local[1]), fabsf(local[2])));
    return RAY_OFFSET * sqrt(area) + 16 * FLT_EPSILON * magnitude;
}

void visibility_destroy(visibility *v)
{
    if (!v)
        return;
    if (v->static_scene)
        rtcReleaseScene(v->static_scene);
    for (uint32_t f = 0; v->frames && f < v->frame_count; f++) {
        if (v->frames[f].scene)
            rtcReleaseScene(v->frames[f].scene);
        free(v->frames[f].mesh_of);
    }
    free(v->frames);
    free(v->static_mesh);
    if (v->device)
        rtcReleaseDevice(v->device);
    free(v);
}

/* The scene and its geometry -> mesh map for visibility_next_hit's frame argument (NULL: none). */
static RTCScene hit_scene(const visibility *v, uint32_t frame, const uint32_t **mesh_of)
{
    if (frame == VISIBILITY_STATIC) {
        *mesh_of = v->static_mesh;
        return v->static_scene;
    }
    if (!v->frames || frame >= v->frame_count || !v->frames[frame].scene)
        return NULL;
    *mesh_of = v->frames[frame].mesh_of;
    return v->frames[frame].scene;
}

/* Whether a ray along direction meets a triangle with Embree's geometric normal (nx, ny, nz) from
 * its back: that normal points out of the side whose vertices run counter-clockwise, as the
 * library's triangle_normal does. */
static bool meets_back(float nx, float ny, float nz, const float direction[3])
{
    return nx * direction[0] + ny * direction[1] + nz * direction[2] > 0;
}

bool visibility_next_hit(const visibility *v, uint32_t frame, const float origin[3], const float direction[3],
                         float after, uint32_t *mesh_index, float *distance, bool *back)
{
    const uint32_t *mesh_of;
    RTCScene scene = hit_scene(v, frame, &mesh_of);
    if (!scene)
        return false;
    struct RTCRayHit rayhit;
    memset(&rayhit, 0, sizeof rayhit);
    rayhit.ray.org_x = origin[0];
    rayhit.ray.org_y = origin[1];
    rayhit.ray.org_z = origin[2];
    rayhit.ray.dir_x = direction[0];
    rayhit.ray.dir_y = direction[1];
    rayhit.ray.dir_z = direction[2];
    rayhit.ray.tnear = after;
    rayhit.ray.tfar = INFINITY;
    rayhit.ray.mask = ~0u;
    rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    embree_intersect1(scene, &rayhit);
    if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return false;
    *mesh_index = mesh_of[rayhit.hit.geomID];
    *distance = rayhit.ray.tfar;
    *back = meets_back(rayhit.hit.Ng_x, rayhit.hit.Ng_y, rayhit.hit.Ng_z, direction);
    return true;
}

void visibility_first_hits(const visibility *v, uint32_t frame, const float (*origins)[3], const float direction[3],
                           uint32_t count, visibility_hit *hits)
{
    const uint32_t *mesh_of;
    RTCScene scene = hit_scene(v, frame, &mesh_of);
    memset(hits, 0, count * sizeof *hits);
    if (!scene)
        return;
    struct RTCRayHit16 rays __attribute__((aligned(64)));
    int valid[VISIBILITY_PACKET] __attribute__((aligned(64)));
    memset(&rays, 0, sizeof rays);
    for (uint32_t i = 0; i < VISIBILITY_PACKET; i++) {
        valid[i] = i < count ? -1 : 0;
        uint32_t k = i < count ? i : 0;
        rays.ray.org_x[i] = origins[k][0];
        rays.ray.org_y[i] = origins[k][1];
        rays.ray.org_z[i] = origins[k][2];
        rays.ray.dir_x[i] = direction[0];
        rays.ray.dir_y[i] = direction[1];
        rays.ray.dir_z[i] = direction[2];
        rays.ray.tnear[i] = 0;
        rays.ray.tfar[i] = INFINITY;
        rays.ray.mask[i] = ~0u;
        rays.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    }
    embree_intersect16(valid, scene, &rays);
    for (uint32_t i = 0; i < count; i++) {
        if (rays.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID)
            continue;
        hits[i].found = true;
        hits[i].mesh = mesh_of[rays.hit.geomID[i]];
        hits[i].distance = rays.ray.tfar[i];
        hits[i].back = meets_back(rays.hit.Ng_x[i], rays.hit.Ng_y[i], rays.hit.Ng_z[i], direction);
    }
}

bool visibility_frame_box(const visibility *v, uint32_t frame, double lo[3], double hi[3])
{
    const box *b = &v->dynamic_bounds;
    if (frame != VISIBILITY_STATIC) {
        if (!v->frames || frame >= v->frame_count || !v->frames[frame].scene)
            return false;
        b = &v->frames[frame].bounds;
    } else if (!(b->lo[0] <= b->hi[0])) {
        return false;
    }
    for (int a = 0; a < 3; a++) {
        lo[a] = b->lo[a] + v->origin[a];
        hi[a] = b->hi[a] + v->origin[a];
    }
    return true;
}

animrad_result visibility_query_init(visibility_query *q, uint32_t frame_count)
{
    memset(q, 0, sizeof *q);
    q->mask_words = (frame_count + 63) / 64;
    q->masks = calloc((size_t)VISIBILITY_PACKET * q->mask_words, sizeof *q->masks);
    return q->masks ? ANIMRAD_OK : ANIMRAD_ERROR_OUT_OF_MEMORY;
}

void visibility_query_free(visibility_query *q)
{
    free(q->masks);
    q->masks = NULL;
}

/* Sets out[i] (-1 or 0, Embree's valid flags) to whether lane i of lanes has a segment
 * origin + t dir, t in [0, 1], that meets b (slab test with the directions' reciprocals). Written
 * lane-wise with comparisons rather than fminf, so that it compiles to SIMD minimum and maximum. */
static bool segments_meet_box(const box *b, const float origin[3], const float (*inverse)[VISIBILITY_PACKET],
                              const int *lanes, int *out)
{
    float t0[VISIBILITY_PACKET], t1[VISIBILITY_PACKET];
    for (int i = 0; i < VISIBILITY_PACKET; i++) {
        t0[i] = 0.0f;
        t1[i] = 1.0f;
    }
    for (int a = 0; a < 3; a++) {
        float lo = b->lo[a] - origin[a], hi = b->hi[a] - origin[a];
        for (int i = 0; i < VISIBILITY_PACKET; i++) {
            float near = lo * inverse[a][i], far = hi * inverse[a][i];
            float enter = near < far ? near : far, leave = near < far ? far : near;
            t0[i] = t0[i] > enter ? t0[i] : enter;
            t1[i] = t1[i] < leave ? t1[i] : leave;
        }
    }
    int any = 0;
    for (int i = 0; i < VISIBILITY_PACKET; i++) {
        out[i] = t0[i] <= t1[i] ? lanes[i] : 0;
        any |= out[i];
    }
    return any != 0;
}

void visibility_trace(const visibility *v, visibility_query *q, const float origin[3], const float (*targets)[3],
                      uint32_t count, const uint64_t *frames)
{
    struct RTCRay16 rays __attribute__((aligned(64)));
    int valid[VISIBILITY_PACKET] __attribute__((aligned(64)));
    uint32_t words = q->mask_words;
    for (uint32_t i = 0; i < VISIBILITY_PACKET; i++) {
        valid[i] = i < count ? -1 : 0;
        uint32_t k = i < count ? i : 0;
        rays.org_x[i] = origin[0];
        rays.org_y[i] = origin[1];
        rays.org_z[i] = origin[2];
        rays.dir_x[i] = targets[k][0] - origin[0];
        rays.dir_y[i] = targets[k][1] - origin[1];
        rays.dir_z[i] = targets[k][2] - origin[2];
        rays.tnear[i] = 0.0f;
        rays.tfar[i] = 1.0f;
        rays.time[i] = 0.0f;
        rays.mask[i] = ~0u;
        rays.id[i] = i;
        rays.flags[i] = 0;
    }
    q->rays += count;

    embree_query query;
    embree_query_init_coherent(&query); /* one origin, one target patch */
    if (v->has_static)
        embree_occluded16(valid, v->static_scene, &query, &rays);

    uint32_t unblocked = 0;
    for (uint32_t i = 0; i < count; i++) {
        uint64_t *mask = q->masks + (size_t)i * words;
        if (rays.tfar[i] < 0) { /* Embree marks an occluded ray with tfar = -inf */
            memset(mask, 0, words * sizeof *mask);
            valid[i] = 0;
            continue;
        }
        memcpy(mask, frames, words * sizeof *mask);
        unblocked++;
    }
    if (!v->frames || unblocked == 0)
        return;
    q->dynamic_rays += unblocked;

    /* A zero direction component gets a huge finite reciprocal: no 0 * inf in the slab test. */
    float inverse[3][VISIBILITY_PACKET];
    for (int i = 0; i < VISIBILITY_PACKET; i++) {
        const float d[3] = {rays.dir_x[i], rays.dir_y[i], rays.dir_z[i]};
        for (int a = 0; a < 3; a++)
            inverse[a][i] = 1.0f / (fabsf(d[a]) > FLT_MIN ? d[a] : copysignf(FLT_MIN, d[a]));
    }
    int near_dynamic[VISIBILITY_PACKET];
    if (!segments_meet_box(&v->dynamic_bounds, origin, (const float(*)[VISIBILITY_PACKET])inverse, valid,
                           near_dynamic))
        return;
    for (uint32_t w = 0; w < words; w++) {
        for (uint64_t bits = frames[w]; bits; bits &= bits - 1) {
            uint32_t frame = 64 * w + (uint32_t)__builtin_ctzll(bits);
            const frame_scene *fs = &v->frames[frame];
            int lanes[VISIBILITY_PACKET] __attribute__((aligned(64)));
            if (!fs->scene || !segments_meet_box(&fs->bounds, origin, (const float(*)[VISIBILITY_PACKET])inverse,
                                                 near_dynamic, lanes))
                continue;
            embree_occluded16(lanes, fs->scene, &query, &rays);
            uint64_t bit = (uint64_t)1 << (frame & 63);
            for (uint32_t i = 0; i < count; i++) {
                q->frame_queries += lanes[i] != 0;
                if (lanes[i] && rays.tfar[i] < 0) {
                    q->masks[(size_t)i * words + w] &= ~bit;
                    q->filter_calls++;
                    rays.tfar[i] = 1.0f; /* open again for the ray's next frame */
                }
            }
        }
    }
}
