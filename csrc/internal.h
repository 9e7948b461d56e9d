/* Internal declarations shared by the library's source files. Not installed. */
#ifndef ANIMRAD_INTERNAL_H
#define ANIMRAD_INTERNAL_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "animrad.h"
#include "animrad_experimental.h"
#include "util.h"

/* A mesh as the scene stores it: owned copies of the caller's arrays plus what validation found. */
typedef struct mesh {
    char *name;
    animrad_mesh_desc desc; /* pointers into the owned arrays below; desc.name == name */
    float *positions, *corner_normals, *reflectance, *emission;
    uint32_t *triangle_vertices, *triangle_corners, *triangle_faces;
    uint8_t *presence;
    uint8_t *triangle_valid; /* 0 for degenerate triangles */
    animrad_mesh_info info;
} mesh;

typedef struct light {
    char *name;
    animrad_light_desc desc; /* pointers into the owned arrays below */
    float *position, *direction, *intensity;
} light;

typedef struct solver solver; /* built at the first solve: receivers, faces, Embree scenes */

struct animrad_scene {
    uint32_t frame_count;
    mesh *meshes;
    uint32_t mesh_count, mesh_capacity;
    light *lights;
    uint32_t light_count, light_capacity;
    char **warnings;
    uint32_t warning_count;
    char error[1024];
    solver *solver;      /* NULL until the first solve */
    bool solve_started;  /* meshes and lights are frozen from then on */
    bool has_results;    /* the last solve ended OK or cancelled */
    bool results_here;   /* its corner values are in this process (a shared solve's are on process 0) */
    animrad_stats stats;
    animrad_experimental_stats experimental_stats;
    animrad_shot_record *history;
    size_t history_count, history_capacity;
};

/* What csrc/scene_mesh.c and csrc/scene_light.c share of csrc/scene.c. */
/* Adds a warning (printf-style); warnings beyond a fixed number are dropped. */
void scene_add_warning(animrad_scene *scene, const char *format, ...) ANIMRAD_PRINTF(2);
/* name, or "kind index" for NULL, copied into a new string of at most 255 bytes; NULL when out of memory. */
char *scene_copy_name(const char *name, const char *kind, uint32_t index);
/* Copies count elements of element_size bytes; *out is NULL for a NULL source. what names the
 * mesh or light in the message. */
animrad_result scene_copy_array(animrad_scene *scene, const char *what, const void *source, size_t count,
                                size_t element_size, void **out);
/* Element counts of a per-item array of `width` values given once or once per frame; false on overflow. */
bool scene_array_count(size_t items, size_t width, bool per_frame, uint32_t frames, size_t *out);
/* The checks every add starts with (a scene, not solving yet, a description); on success *name is
 * the new mesh's or light's name (given_name or "kind index"), which the caller owns. */
animrad_result scene_begin_add(animrad_scene *scene, bool has_desc, const char *kind, const char *plural,
                               const char *given_name, uint32_t index, char **name);
/* Room for one more element in *array (capacity doubles); false when out of memory. */
bool scene_reserve(void **array, uint32_t *capacity, uint32_t count, size_t element_size);
/* NULL-safe for the arrays a failed add left unset. */
void scene_mesh_free(mesh *m);
void scene_light_free(light *l);

/* Is options NULL or of this library's struct_size (api_info.c)? */
bool animrad_options_size_ok(const animrad_options *options);

/* Refuses a solve whose memory estimate exceeds animrad_memory_budget() or overflows (memory.c):
 * ANIMRAD_ERROR_LIMIT with the estimate and the largest mesh in the scene's message. With a
 * distribution, the estimate is this process's share (§13a, §14). */
animrad_result animrad_check_memory(animrad_scene *scene, const animrad_options *options,
                                    const animrad_distribution *distribution);

/* Is mesh m present in frame f? */
static inline bool mesh_present(const mesh *m, uint32_t frame)
{
    return m->presence == NULL || m->presence[frame] != 0;
}
/* Positions of mesh m in frame f (the single set for static positions). */
static inline const float *mesh_positions(const mesh *m, uint32_t frame)
{
    return m->positions + (m->desc.positions_per_frame ? (size_t)frame * m->desc.vertex_count * 3 : 0);
}
static inline const float *mesh_corner_normals(const mesh *m, uint32_t frame)
{
    return m->corner_normals + (m->desc.positions_per_frame ? (size_t)frame * m->desc.corner_count * 3 : 0);
}
static inline const float *mesh_reflectance(const mesh *m, uint32_t frame)
{
    return m->reflectance + (m->desc.reflectance_per_frame ? (size_t)frame * m->desc.face_count * 3 : 0);
}
/* Emission of mesh m in frame f, or NULL when the mesh emits nothing. */
static inline const float *mesh_emission(const mesh *m, uint32_t frame)
{
    if (!m->emission)
        return NULL;
    return m->emission + (m->desc.emission_per_frame ? (size_t)frame * m->desc.face_count * 3 : 0);
}

/* What the scene and its results need of the solver (csrc/solver/solve.c). NULL-safe destroy. */
void solver_destroy(solver *s);
/* Writes corner_count * 3 floats for every output corner of a mesh in one frame: its outgoing
 * radiance, or with incoming the light falling on it (its receiver's gathered radiance). */
void solver_corner_light(const solver *s, uint32_t mesh_index, uint32_t frame, bool incoming, float *out_rgb);

#endif
