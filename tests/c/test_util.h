/* Shared helpers for the C tests: assertions that report file and line, and builders for the
 * small meshes the tests use (planar quad grids and closed boxes), as plain arrays. */
#ifndef ANIMRAD_TEST_UTIL_H
#define ANIMRAD_TEST_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "animrad.h"
#include "animrad_experimental.h"

extern int test_failures;

#define CHECK(cond)                                                                        \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);       \
            test_failures++;                                                               \
        }                                                                                  \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                              \
    do {                                                                                   \
        double check_a_ = (double)(a), check_b_ = (double)(b);                             \
        if (!(check_a_ - check_b_ <= (tol) && check_b_ - check_a_ <= (tol))) {             \
            fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.9g, %s = %.9g (tol %g)\n",   \
                    __FILE__, __LINE__, #a, check_a_, #b, check_b_, (double)(tol));        \
            test_failures++;                                                               \
        }                                                                                  \
    } while (0)

#define CHECK_OK(expr)                                                                     \
    do {                                                                                   \
        animrad_result check_r_ = (expr);                                                  \
        if (check_r_ != ANIMRAD_OK) {                                                      \
            fprintf(stderr, "%s:%d: %s returned %s\n", __FILE__, __LINE__, #expr,          \
                    animrad_result_string(check_r_));                                      \
            test_failures++;                                                               \
        }                                                                                  \
    } while (0)

/* Ends main(): prints a summary line and returns the exit status. */
int test_finish(const char *name);

/* A mesh under construction: growable arrays in animrad_mesh_desc layout, one frame. Every
 * quad is one output face of two triangles with four output corners of its own (hard edges). */
typedef struct test_mesh {
    float *positions;       /* 3 per vertex */
    float *corner_normals;  /* 3 per corner */
    uint32_t *triangle_vertices, *triangle_corners, *triangle_faces;
    float *reflectance;     /* 3 per face */
    float *emission;        /* 3 per face */
    uint32_t vertex_count, corner_count, triangle_count, face_count;
} test_mesh;

/* Appends an n x n grid of quads spanning origin + [0,1]^2 * (edge_u, edge_v). The front side
 * (normal) is edge_u x edge_v. All faces get the given reflectance and emission (RGB gray). */
void test_mesh_add_grid(test_mesh *mesh, const double origin[3], const double edge_u[3],
                        const double edge_v[3], uint32_t n, float reflectance, float emission);

/* Appends the six inward-facing walls of the box [lo, hi], each an n x n grid. */
void test_mesh_add_box(test_mesh *mesh, const double lo[3], const double hi[3], uint32_t n,
                       float reflectance, float emission);

/* Appends the six outward-facing sides of the solid box [lo, hi] (an object inside a room). */
void test_mesh_add_solid_box(test_mesh *mesh, const double lo[3], const double hi[3], uint32_t n,
                             float reflectance, float emission);

/* Appends a closed torus around the z axis through center (major and minor radii), segments x rings
 * quads facing out, flat shaded: a curved surface whose inner side sees itself. */
void test_mesh_add_torus(test_mesh *mesh, const double center[3], double major, double minor, uint32_t segments,
                         uint32_t rings, float reflectance, float emission);

/* The vertex of every output corner (corner_count entries; malloc'd, the caller frees). */
uint32_t *test_mesh_corner_vertices(const test_mesh *mesh);

/* A descriptor pointing into the mesh's arrays (static, constant materials). */
animrad_mesh_desc test_mesh_desc(const test_mesh *mesh, const char *name);

void test_mesh_free(test_mesh *mesh);

/* Per-frame arrays (malloc'd, the caller frees): count floats repeated for every frame, or point
 * triples moved by offsets[f] in frame f. */
float *test_frames_repeated(const float *values, size_t count, uint32_t frames);
float *test_frames_translated(const float *xyz, uint32_t point_count, uint32_t frames,
                              const double (*offsets)[3]);

/* Scene calls that count a failure and print the scene's message when they do not succeed. */
animrad_scene *test_scene_create(uint32_t frame_count);
uint32_t test_add_mesh(animrad_scene *scene, const animrad_mesh_desc *desc); /* UINT32_MAX on failure */
void test_solve(animrad_scene *scene, const animrad_options *options);
void test_solve_experimental(animrad_scene *scene, const animrad_options *options,
                             const animrad_experimental_options *experimental);
/* A solve whose frames are replayed as one-frame scenes: with whole faces, the elements every
 * one-frame scene has too (animrad_experimental_options.whole_faces). */
void test_solve_whole_faces(animrad_scene *scene, const animrad_options *options);
/* A replay of sequence (animrad_experimental_options.shooter_sequence) with options (NULL: defaults),
 * with whole faces. */
void test_solve_sequence(animrad_scene *scene, const animrad_options *options, const uint64_t *sequence,
                         size_t length);

/* Corner radiance of a mesh in a frame (corner_count * 3 floats, malloc'd; *out_count may be NULL). */
float *test_corner_radiance(animrad_scene *scene, uint32_t mesh_index, uint32_t frame,
                            size_t *out_count);
/* The same for the incoming light (animrad_get_corner_incoming). */
float *test_corner_incoming(animrad_scene *scene, uint32_t mesh_index, uint32_t frame, size_t *out_count);
typedef float *(*test_corner_reader)(animrad_scene *scene, uint32_t mesh_index, uint32_t frame,
                                     size_t *out_count);

/* Checks that every mesh of scene a in frame_a reads what the same mesh of scene b reads in
 * frame_b: bitwise when relative is 0, else within relative * max(|a|, |b|) + absolute. */
void test_check_frames_match(animrad_scene *a, uint32_t frame_a, animrad_scene *b,
                             uint32_t frame_b, double relative, double absolute);
/* The same for the values read by read (test_corner_radiance or test_corner_incoming). */
void test_check_values_match(test_corner_reader read, animrad_scene *a, uint32_t frame_a, animrad_scene *b,
                             uint32_t frame_b, double relative, double absolute);

/* The scene of the solver comparisons: mesh 0 a room (inward box [0,4]x[0,4]x[0,3], wall_n x wall_n
 * faces per wall, reflectance 0.6, the middle of the ceiling emitting 1), mesh 1 a static crate,
 * mesh 2 a small box that moves, changes reflectance and emits differently in each motion frame
 * (the motion repeats every 4 frames; motion frame 1 emits nothing). */
typedef enum test_object_motion {
    TEST_OBJECT_STATIC, /* motion frame first_frame, given once (a static mesh) */
    TEST_OBJECT_MOVING, /* motion frame first_frame + f in frame f, given per frame */
    TEST_OBJECT_STILL   /* motion frame first_frame in every frame, given per frame */
} test_object_motion;

animrad_scene *test_room_scene(uint32_t wall_n, uint32_t frame_count, test_object_motion motion,
                               uint32_t first_frame);

/* Appends an n x n grid like test_mesh_add_grid with its lines at lines[0..n] (fractions of both
 * edges, increasing from 0 to 1), for receivers at chosen distances from an edge. */
void test_mesh_add_grid_lines(test_mesh *mesh, const double origin[3], const double edge_u[3],
                              const double edge_v[3], const double *lines, uint32_t n, float reflectance,
                              float emission);

/* Adds a static mesh with constant materials; UINT32_MAX on failure (counted). */
uint32_t test_add_test_mesh(animrad_scene *scene, const test_mesh *mesh, const char *name);

/* The shot history of the last solve (malloc'd, the caller frees); *out_count its length. */
animrad_shot_record *test_history(animrad_scene *scene, size_t *out_count);

/* Checks that two solves shot the same shooters in the same frames with bitwise equal residuals;
 * returns the number of shots of a. */
size_t test_check_same_history(animrad_scene *a, animrad_scene *b);

/* The number of shots after which the total unshot power (animrad_shot_record.residual) grew by
 * more than relative_slack; prints the first. */
size_t test_residual_increases(animrad_scene *scene, double relative_slack, const char *label);

/* The shooters of the last solve in shot order (malloc'd, the caller frees), without the shots of
 * mesh skip_mesh (UINT32_MAX keeps all): a replay sequence for a scene without that mesh. */
uint64_t *test_shooter_sequence(animrad_scene *scene, uint32_t skip_mesh, size_t *out_length);

/* A frame of a simultaneous solve equals the one-frame scene of that frame replaying its shots
 * bitwise only where every face shoots alone: a patch's receivers refine it where a shadow's edge
 * crosses it in any frame, so with patches the frames share their refinement (docs/ALGORITHM.md
 * §10a). The solves of the replay tests use these options: single faces, one thread. */
animrad_options test_replay_options(void);

/* Solves replaying exactly these shooters (one thread), checking that every one was shot. */
void test_solve_replay(animrad_scene *scene, const uint64_t *sequence, size_t length);
/* Checks that every frame of scene's last solve (made with test_replay_options) reads bitwise what
 * a scene of that frame alone reads replaying the same shots. */
void test_check_frames_replayed(animrad_scene *scene);

/* The number of non-finite corner values over every mesh and frame of a solved scene. */
size_t test_nonfinite_values(animrad_scene *scene);

/* A new scene holding frames[0..count-1] of source (every mesh and light, with the same indices):
 * frame k of the result is frame frames[k] of source. Per-frame data stays per frame only when
 * count > 1, so a one-frame slice traces every mesh as static. Failures are counted. */
animrad_scene *test_scene_frames(const animrad_scene *source, const uint32_t *frames, uint32_t count);

/* A memory figure of the process from /proc/self/status in KiB, or -1 where the kernel does not
 * report it: "VmHWM" is the peak resident memory since the last test_reset_peak_memory() (reset
 * through /proc/self/clear_refs), "RssAnon" and "RssFile" the resident memory now, anonymous and
 * mapped from files. */
long test_memory_status_kib(const char *field);
void test_reset_peak_memory(void);

/* Closed-form point-to-rectangle form factors (Howell's catalogue), independent of the library.
 * Parallel: a receiver facing a rectangle at distance height, the rectangle spanning
 * [x0, x1] x [y0, y1] in the receiver's frame (the receiver at the origin).
 * Perpendicular: a receiver at distance c from the line where its plane meets the rectangle's
 * plane, facing along the rectangle's plane; the rectangle spans [0, depth] away from that line
 * and [y0, y1] along it (the receiver at y = 0). */
double test_ff_parallel_rectangle(double height, double x0, double x1, double y0, double y1);
double test_ff_perpendicular_rectangle(double c, double depth, double y0, double y1);

#endif
