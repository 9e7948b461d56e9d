#include "test_util.h"

#include <math.h>
#include <string.h>

int test_failures = 0;

int test_finish(const char *name)
{
    if (test_failures == 0) {
        printf("%s: all checks passed\n", name);
        return 0;
    }
    printf("%s: %d checks failed\n", name, test_failures);
    return 1;
}

static void *grow(void *array, size_t count, size_t element_size)
{
    void *grown = realloc(array, count * element_size);
    if (!grown) {
        fprintf(stderr, "test_util: out of memory\n");
        exit(2);
    }
    return grown;
}

void test_mesh_add_grid(test_mesh *mesh, const double origin[3], const double edge_u[3],
                        const double edge_v[3], uint32_t n, float reflectance, float emission)
{
    double normal[3] = {edge_u[1] * edge_v[2] - edge_u[2] * edge_v[1],
                        edge_u[2] * edge_v[0] - edge_u[0] * edge_v[2],
                        edge_u[0] * edge_v[1] - edge_u[1] * edge_v[0]};
    double length = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    uint32_t first_vertex = mesh->vertex_count;
    uint32_t side = n + 1;

    mesh->positions = grow(mesh->positions, (size_t)(mesh->vertex_count + side * side) * 3, sizeof(float));
    for (uint32_t j = 0; j < side; j++) {
        for (uint32_t i = 0; i < side; i++) {
            float *p = mesh->positions + 3 * (size_t)mesh->vertex_count++;
            for (int k = 0; k < 3; k++)
                p[k] = (float)(origin[k] + edge_u[k] * i / n + edge_v[k] * j / n);
        }
    }
    uint32_t quads = n * n;
    mesh->corner_normals = grow(mesh->corner_normals, (size_t)(mesh->corner_count + 4 * quads) * 3, sizeof(float));
    mesh->triangle_vertices = grow(mesh->triangle_vertices, (size_t)(mesh->triangle_count + 2 * quads) * 3, sizeof(uint32_t));
    mesh->triangle_corners = grow(mesh->triangle_corners, (size_t)(mesh->triangle_count + 2 * quads) * 3, sizeof(uint32_t));
    mesh->triangle_faces = grow(mesh->triangle_faces, (size_t)(mesh->triangle_count + 2 * quads), sizeof(uint32_t));
    mesh->reflectance = grow(mesh->reflectance, (size_t)(mesh->face_count + quads) * 3, sizeof(float));
    mesh->emission = grow(mesh->emission, (size_t)(mesh->face_count + quads) * 3, sizeof(float));
    for (uint32_t j = 0; j < n; j++) {
        for (uint32_t i = 0; i < n; i++) {
            uint32_t v[4] = {first_vertex + j * side + i, first_vertex + j * side + i + 1,
                             first_vertex + (j + 1) * side + i + 1, first_vertex + (j + 1) * side + i};
            uint32_t c = mesh->corner_count, f = mesh->face_count, t = mesh->triangle_count;
            for (int k = 0; k < 4; k++)
                for (int a = 0; a < 3; a++)
                    mesh->corner_normals[3 * (size_t)(c + k) + a] = (float)(normal[a] / length);
            const uint32_t tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
            for (int s = 0; s < 2; s++) {
                for (int k = 0; k < 3; k++) {
                    mesh->triangle_vertices[3 * (size_t)(t + s) + k] = v[tri[s][k]];
                    mesh->triangle_corners[3 * (size_t)(t + s) + k] = c + tri[s][k];
                }
                mesh->triangle_faces[t + s] = f;
            }
            for (int a = 0; a < 3; a++) {
                mesh->reflectance[3 * (size_t)f + a] = reflectance;
                mesh->emission[3 * (size_t)f + a] = emission;
            }
            mesh->corner_count += 4;
            mesh->triangle_count += 2;
            mesh->face_count += 1;
        }
    }
}

void test_mesh_add_box(test_mesh *mesh, const double lo[3], const double hi[3], uint32_t n,
                       float reflectance, float emission)
{
    double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    /* Each wall: origin, edge_u, edge_v with edge_u x edge_v pointing into the box. */
    const double walls[6][3][3] = {
        {{lo[0], lo[1], lo[2]}, {0, dy, 0}, {dx, 0, 0}},  /* floor z = lo, normal +z */
        {{lo[0], lo[1], hi[2]}, {dx, 0, 0}, {0, dy, 0}},  /* ceiling, normal -z */
        {{lo[0], lo[1], lo[2]}, {dx, 0, 0}, {0, 0, dz}},  /* y = lo, normal +y */
        {{lo[0], hi[1], lo[2]}, {0, 0, dz}, {dx, 0, 0}},  /* y = hi, normal -y */
        {{lo[0], lo[1], lo[2]}, {0, 0, dz}, {0, dy, 0}},  /* x = lo, normal +x */
        {{hi[0], lo[1], lo[2]}, {0, dy, 0}, {0, 0, dz}},  /* x = hi, normal -x */
    };
    for (int w = 0; w < 6; w++)
        test_mesh_add_grid(mesh, walls[w][0], walls[w][1], walls[w][2], n, reflectance, emission);
}

animrad_mesh_desc test_mesh_desc(const test_mesh *mesh, const char *name)
{
    animrad_mesh_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.name = name;
    desc.vertex_count = mesh->vertex_count;
    desc.triangle_count = mesh->triangle_count;
    desc.corner_count = mesh->corner_count;
    desc.face_count = mesh->face_count;
    desc.triangle_vertices = mesh->triangle_vertices;
    desc.triangle_corners = mesh->triangle_corners;
    desc.triangle_faces = mesh->triangle_faces;
    desc.positions = mesh->positions;
    desc.corner_normals = mesh->corner_normals;
    desc.reflectance = mesh->reflectance;
    desc.emission = mesh->emission;
    return desc;
}

void test_mesh_free(test_mesh *mesh)
{
    free(mesh->positions);
    free(mesh->corner_normals);
    free(mesh->triangle_vertices);
    free(mesh->triangle_corners);
    free(mesh->triangle_faces);
    free(mesh->reflectance);
    free(mesh->emission);
    memset(mesh, 0, sizeof *mesh);
}
