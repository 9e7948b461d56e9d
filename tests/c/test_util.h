/* Shared helpers for the C tests: assertions that report file and line, and builders for the
 * small meshes the tests use (planar quad grids and closed boxes), as plain arrays. */
#ifndef ANIMRAD_TEST_UTIL_H
#define ANIMRAD_TEST_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "animrad.h"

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

/* A descriptor pointing into the mesh's arrays (static, constant materials). */
animrad_mesh_desc test_mesh_desc(const test_mesh *mesh, const char *name);

void test_mesh_free(test_mesh *mesh);

#endif
