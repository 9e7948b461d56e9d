/* Scene files: an exact round trip of everything a scene holds, and a reader that refuses every
 * truncated, corrupted or foreign file with the documented code instead of crashing. */
#define _POSIX_C_SOURCE 200809L

#include "test_util.h"

#include <dirent.h>
#include <string.h>
#include <unistd.h>

enum { FRAMES = 3 };

static char temp_dir[64];

static void temp_path(char *out, size_t capacity, const char *name)
{
    snprintf(out, capacity, "%s/%s", temp_dir, name);
}

/* ---------------------------------------------------------------------------------------------
 * Building scenes
 * ------------------------------------------------------------------------------------------- */

/* One quad, moved up by 0.25 per frame, with per-frame reflectance and emission and absent in
 * frame 1. The arrays live in the caller's storage until the mesh is added. */
typedef struct dynamic_quad {
    test_mesh base;
    float positions[FRAMES * 4 * 3];
    float normals[FRAMES * 4 * 3];
    float reflectance[FRAMES * 3];
    float emission[FRAMES * 3];
    uint8_t presence[FRAMES];
} dynamic_quad;

static animrad_mesh_desc dynamic_quad_desc(dynamic_quad *q, uint32_t frames)
{
    const double origin[3] = {0, 0, 1}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
    memset(q, 0, sizeof *q);
    test_mesh_add_grid(&q->base, origin, u, v, 1, 0.5f, 0.0f);
    for (uint32_t f = 0; f < frames; f++) {
        for (uint32_t i = 0; i < 4 * 3; i++) {
            q->positions[f * 12 + i] = q->base.positions[i] + (i % 3 == 2 ? 0.25f * (float)f : 0.0f);
            q->normals[f * 12 + i] = q->base.corner_normals[i];
        }
        for (uint32_t c = 0; c < 3; c++) {
            q->reflectance[f * 3 + c] = 0.1f * (float)(c + 1) + 0.2f * (float)f;
            q->emission[f * 3 + c] = (float)(f * 3 + c);
        }
        q->presence[f] = f != 1;
    }
    animrad_mesh_desc desc = test_mesh_desc(&q->base, "moving quad");
    desc.positions = q->positions;
    desc.corner_normals = q->normals;
    desc.positions_per_frame = 1;
    desc.reflectance = q->reflectance;
    desc.reflectance_per_frame = 1;
    desc.emission = q->emission;
    desc.emission_per_frame = 1;
    desc.presence = q->presence;
    return desc;
}

static void add_dynamic_quad(animrad_scene *scene)
{
    dynamic_quad q;
    animrad_mesh_desc desc = dynamic_quad_desc(&q, animrad_scene_frame_count(scene));
    CHECK_OK(animrad_scene_add_mesh(scene, &desc, NULL));
    test_mesh_free(&q.base);
}

static void add_spot_light(animrad_scene *scene, animrad_spot_falloff falloff)
{
    float position[FRAMES * 3], direction[FRAMES * 3], intensity[FRAMES * 3];
    for (int f = 0; f < FRAMES; f++) {
        for (int c = 0; c < 3; c++) {
            position[f * 3 + c] = (float)(c + f);
            direction[f * 3 + c] = c == 2 ? -1.0f : 0.1f * (float)f;
            intensity[f * 3 + c] = 10.0f + (float)(f + c);
        }
    }
    animrad_light_desc spot = {"spot", ANIMRAD_LIGHT_SPOT, position, direction, 1, intensity, 1, 0.8f, 0.25f, falloff, 0, 0};
    CHECK_OK(animrad_scene_add_light(scene, &spot, NULL));
}

/* Everything a scene can hold: a static mesh without emission, the dynamic quad, and one light
 * of each type and spot falloff (the file codes them as light types 1 and 3), the sun casting no
 * shadows, the last a distant set of three directions with an intensity per frame. */
static animrad_scene *full_scene(void)
{
    animrad_scene *scene = NULL;
    CHECK_OK(animrad_scene_create(FRAMES, &scene));
    if (!scene)
        return NULL;
    test_mesh floor;
    memset(&floor, 0, sizeof floor);
    const double origin[3] = {0, 0, 0}, u[3] = {2, 0, 0}, v[3] = {0, 2, 0};
    test_mesh_add_grid(&floor, origin, u, v, 2, 0.7f, 0.0f);
    animrad_mesh_desc desc = test_mesh_desc(&floor, "floor");
    desc.emission = NULL;
    CHECK_OK(animrad_scene_add_mesh(scene, &desc, NULL));
    test_mesh_free(&floor);
    add_dynamic_quad(scene);

    const float point_position[3] = {1, 1, 3}, point_intensity[3] = {5, 4, 3};
    animrad_light_desc point = {"point", ANIMRAD_LIGHT_POINT, point_position, NULL, 0, point_intensity, 0, 0, 0, 0, 0, 0};
    CHECK_OK(animrad_scene_add_light(scene, &point, NULL));
    add_spot_light(scene, ANIMRAD_SPOT_FALLOFF_COSINE);
    const float sun_direction[3] = {0.3f, 0.2f, -1}, sun_intensity[3] = {1, 1, 0.5f};
    animrad_light_desc sun = {NULL, ANIMRAD_LIGHT_SUN, NULL, sun_direction, 0, sun_intensity, 0, 0, 0, 0, 0, 1};
    CHECK_OK(animrad_scene_add_light(scene, &sun, NULL));
    add_spot_light(scene, ANIMRAD_SPOT_FALLOFF_NONE);
    const float set_directions[9] = {0, 0, -1, 0.5f, 0, -1, 0, -0.5f, -1};
    float set_intensity[9 * FRAMES];
    for (int i = 0; i < 9 * FRAMES; i++)
        set_intensity[i] = 0.25f * (float)(i % 5);
    animrad_light_desc set = {"world", ANIMRAD_LIGHT_DISTANT_SET, NULL, set_directions, 0, set_intensity, 1, 0, 0, 0, 3, 0};
    CHECK_OK(animrad_scene_add_light(scene, &set, NULL));
    return scene;
}

/* ---------------------------------------------------------------------------------------------
 * Comparing scenes
 * ------------------------------------------------------------------------------------------- */

/* Both NULL, or both holding the same count elements of size bytes. */
static int same_array(const void *a, const void *b, size_t count, size_t size)
{
    if (!a || !b)
        return a == b;
    return memcmp(a, b, count * size) == 0;
}

static int same_name(const char *a, const char *b)
{
    return (!a && !b) || (a && b && strcmp(a, b) == 0);
}

static void check_same_mesh(const animrad_scene *a, const animrad_scene *b, uint32_t index)
{
    animrad_mesh_desc x, y;
    CHECK_OK(animrad_scene_get_mesh(a, index, &x));
    CHECK_OK(animrad_scene_get_mesh(b, index, &y));
    uint32_t frames = animrad_scene_frame_count(a);
    CHECK(same_name(x.name, y.name));
    CHECK(x.vertex_count == y.vertex_count && x.triangle_count == y.triangle_count);
    CHECK(x.corner_count == y.corner_count && x.face_count == y.face_count);
    CHECK(x.positions_per_frame == y.positions_per_frame);
    CHECK(x.reflectance_per_frame == y.reflectance_per_frame);
    CHECK(!x.emission || x.emission_per_frame == y.emission_per_frame);
    if (x.vertex_count != y.vertex_count || x.triangle_count != y.triangle_count ||
        x.corner_count != y.corner_count || x.face_count != y.face_count)
        return;
    size_t position_frames = x.positions_per_frame ? frames : 1;
    size_t reflectance_frames = x.reflectance_per_frame ? frames : 1;
    size_t emission_frames = x.emission_per_frame ? frames : 1;
    CHECK(same_array(x.triangle_vertices, y.triangle_vertices, 3 * (size_t)x.triangle_count, sizeof(uint32_t)));
    CHECK(same_array(x.triangle_corners, y.triangle_corners, 3 * (size_t)x.triangle_count, sizeof(uint32_t)));
    CHECK(same_array(x.triangle_faces, y.triangle_faces, x.triangle_count, sizeof(uint32_t)));
    CHECK(same_array(x.positions, y.positions, 3 * x.vertex_count * position_frames, sizeof(float)));
    CHECK(same_array(x.corner_normals, y.corner_normals, 3 * x.corner_count * position_frames, sizeof(float)));
    CHECK(same_array(x.reflectance, y.reflectance, 3 * x.face_count * reflectance_frames, sizeof(float)));
    CHECK(same_array(x.emission, y.emission, 3 * x.face_count * emission_frames, sizeof(float)));
    CHECK(same_array(x.presence, y.presence, frames, 1));
}

static void check_same_light(const animrad_scene *a, const animrad_scene *b, uint32_t index)
{
    animrad_light_desc x, y;
    CHECK_OK(animrad_scene_get_light(a, index, &x));
    CHECK_OK(animrad_scene_get_light(b, index, &y));
    size_t directions = x.type == ANIMRAD_LIGHT_DISTANT_SET ? x.direction_count : 1;
    size_t transform = 3 * directions * (x.transform_per_frame ? animrad_scene_frame_count(a) : 1);
    size_t intensity = 3 * directions * (x.intensity_per_frame ? animrad_scene_frame_count(a) : 1);
    CHECK(same_name(x.name, y.name));
    CHECK(x.type == y.type && x.spot_falloff == y.spot_falloff && x.direction_count == y.direction_count);
    CHECK(x.transform_per_frame == y.transform_per_frame && x.intensity_per_frame == y.intensity_per_frame);
    CHECK(x.casts_no_shadows == y.casts_no_shadows);
    CHECK(memcmp(&x.spot_angle, &y.spot_angle, sizeof(float)) == 0);
    CHECK(memcmp(&x.spot_blend, &y.spot_blend, sizeof(float)) == 0);
    if (x.transform_per_frame != y.transform_per_frame || x.intensity_per_frame != y.intensity_per_frame)
        return;
    CHECK(same_array(x.position, y.position, transform, sizeof(float)));
    CHECK(same_array(x.direction, y.direction, transform, sizeof(float)));
    CHECK(same_array(x.intensity, y.intensity, intensity, sizeof(float)));
}

/* Names of the files in the temporary directory, for checking that no temporary file stays. */
static int directory_entries(void)
{
    DIR *dir = opendir(temp_dir);
    int count = 0;
    if (!dir)
        return -1;
    for (struct dirent *e = readdir(dir); e; e = readdir(dir))
        count += strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
    closedir(dir);
    return count;
}

static void test_round_trip(void)
{
    char path[128];
    temp_path(path, sizeof path, "full.animrad");
    animrad_scene *original = full_scene();
    if (!original)
        return;
    CHECK_OK(animrad_scene_write_file(original, path));
    CHECK(strcmp(animrad_scene_last_error(original), "") == 0);
    CHECK(directory_entries() == 1); /* the temporary file was renamed, not left behind */
    /* Writing again replaces the file. */
    CHECK_OK(animrad_scene_write_file(original, path));
    CHECK(directory_entries() == 1);

    animrad_scene *copy = NULL;
    char message[256] = "not cleared";
    CHECK_OK(animrad_scene_read_file(path, &copy, message, sizeof message));
    CHECK(strcmp(message, "") == 0);
    if (copy) {
        CHECK(animrad_scene_frame_count(copy) == FRAMES);
        CHECK(animrad_scene_mesh_count(copy) == 2);
        CHECK(animrad_scene_light_count(copy) == 5);
        for (uint32_t m = 0; m < 2 && m < animrad_scene_mesh_count(copy); m++)
            check_same_mesh(original, copy, m);
        for (uint32_t l = 0; l < 5 && l < animrad_scene_light_count(copy); l++)
            check_same_light(original, copy, l);

        /* Spot-check against the input values, so equal-but-wrong cannot pass. */
        animrad_mesh_desc quad;
        CHECK_OK(animrad_scene_get_mesh(copy, 1, &quad));
        CHECK(strcmp(quad.name, "moving quad") == 0);
        CHECK(quad.positions_per_frame && quad.presence && quad.emission && quad.emission_per_frame);
        if (quad.presence && quad.emission) {
            CHECK(quad.presence[0] && !quad.presence[1] && quad.presence[2]);
            CHECK(quad.positions[2 * 12 + 2] == 1.5f); /* vertex 0 z in frame 2 */
            CHECK(quad.emission[2 * 3 + 1] == 7.0f);
        }
        animrad_mesh_desc floor;
        CHECK_OK(animrad_scene_get_mesh(copy, 0, &floor));
        CHECK(floor.emission == NULL && floor.presence == NULL && !floor.positions_per_frame);
        CHECK(floor.face_count == 4);
        animrad_light_desc spot;
        CHECK_OK(animrad_scene_get_light(copy, 1, &spot));
        CHECK(spot.type == ANIMRAD_LIGHT_SPOT && spot.spot_angle == 0.8f && spot.spot_blend == 0.25f);
        CHECK(spot.spot_falloff == ANIMRAD_SPOT_FALLOFF_COSINE);
        CHECK(spot.intensity[2 * 3 + 2] == 14.0f);
    }
    animrad_scene_destroy(copy);
    animrad_scene_destroy(original);
    remove(path);
}

/* ---------------------------------------------------------------------------------------------
 * Hostile files
 * ------------------------------------------------------------------------------------------- */

typedef struct bytes {
    uint8_t *data;
    size_t size;
} bytes;

/* The dynamic quad and a spot light in FRAMES frames: every optional array present. */
static bytes small_file(void)
{
    bytes file = {NULL, 0};
    char path[128];
    temp_path(path, sizeof path, "small.animrad");
    animrad_scene *scene = NULL;
    CHECK_OK(animrad_scene_create(FRAMES, &scene));
    if (!scene)
        return file;
    add_dynamic_quad(scene);
    add_spot_light(scene, ANIMRAD_SPOT_FALLOFF_COSINE);
    CHECK_OK(animrad_scene_write_file(scene, path));
    animrad_scene_destroy(scene);

    FILE *f = fopen(path, "rb");
    CHECK(f != NULL);
    if (!f)
        return file;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    file.data = malloc((size_t)size);
    if (file.data && fread(file.data, 1, (size_t)size, f) == (size_t)size)
        file.size = (size_t)size;
    fclose(f);
    remove(path);
    CHECK(file.size > 0);
    return file;
}

/* Writes data[0..size) to a file and reads it back; returns the reader's code and message. */
static animrad_result read_bytes(const uint8_t *data, size_t size, char *message, size_t capacity)
{
    char path[128];
    temp_path(path, sizeof path, "hostile.animrad");
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f)
        return ANIMRAD_OK;
    CHECK(fwrite(data, 1, size, f) == size);
    fclose(f);
    animrad_scene *scene = (animrad_scene *)&scene; /* must be reset to NULL on failure */
    animrad_result result = animrad_scene_read_file(path, &scene, message, capacity);
    if (result == ANIMRAD_OK)
        animrad_scene_destroy(scene);
    else
        CHECK(scene == NULL);
    remove(path);
    return result;
}

/* A copy of the file with the little-endian value of width bytes at offset replaced. */
static animrad_result read_patched(const bytes *file, size_t offset, uint64_t value, int width, char *message,
                                   size_t capacity)
{
    uint8_t *copy = malloc(file->size);
    CHECK(copy != NULL && offset + (size_t)width <= file->size);
    if (!copy || offset + (size_t)width > file->size) {
        free(copy);
        return ANIMRAD_OK;
    }
    memcpy(copy, file->data, file->size);
    for (int i = 0; i < width; i++)
        copy[offset + (size_t)i] = (uint8_t)(value >> (8 * i));
    animrad_result result = read_bytes(copy, file->size, message, capacity);
    free(copy);
    return result;
}

/* Offsets in the small file, from the layout in docs/scene-format.md: a 24-byte header, then
 * the mesh record with its name of name_length bytes. */
enum { NAME_LENGTH = 11 /* "moving quad" */, QUAD_TRIANGLES = 2 };
enum {
    OFFSET_VERSION = 8,
    OFFSET_FRAME_COUNT = 12,
    OFFSET_NAME_LENGTH = 24,
    OFFSET_VERTEX_COUNT = 28 + NAME_LENGTH,
    OFFSET_FLAGS = 44 + NAME_LENGTH,
    OFFSET_TRIANGLE_VERTICES = 48 + NAME_LENGTH,                      /* u64 count, then data */
    OFFSET_POSITIONS = 72 + NAME_LENGTH + 28 * QUAD_TRIANGLES         /* u64 count, then data */
};

static int contains(const char *text, const char *part)
{
    return strstr(text, part) != NULL;
}

static void test_truncations(const bytes *file)
{
    char message[512];
    CHECK_OK(read_bytes(file->data, file->size, message, sizeof message));
    for (size_t size = 0; size < file->size; size++) {
        message[0] = '\0';
        animrad_result result = read_bytes(file->data, size, message, sizeof message);
        if (result != ANIMRAD_ERROR_FORMAT && result != ANIMRAD_ERROR_INVALID_ARGUMENT) {
            fprintf(stderr, "truncation to %zu bytes: %s\n", size, animrad_result_string(result));
            test_failures++;
        }
        CHECK(message[0] != '\0');
    }
    /* One byte too many is as wrong as one too few. */
    uint8_t *longer = malloc(file->size + 1);
    if (longer) {
        memcpy(longer, file->data, file->size);
        longer[file->size] = 0;
        CHECK(read_bytes(longer, file->size + 1, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
        CHECK(contains(message, "trailing data (1 bytes)"));
        free(longer);
    }
}

static void test_corruptions(const bytes *file)
{
    char message[512];
    /* The layout offsets must point where the test thinks they do. */
    CHECK(file->data[OFFSET_VERTEX_COUNT] == 4 && file->data[OFFSET_POSITIONS] == FRAMES * 4 * 3);

    /* A huge element count that disagrees with the counts. */
    CHECK(read_patched(file, OFFSET_POSITIONS, UINT64_MAX, 8, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
    CHECK(contains(message, "positions has 18446744073709551615 elements"));
    /* A huge vertex count with the matching element count: the 150 GB of positions it implies
     * are refused because the file is small, before anything is allocated. */
    uint64_t huge = 3ull * UINT32_MAX * FRAMES;
    uint8_t *copy = malloc(file->size);
    if (copy) {
        memcpy(copy, file->data, file->size);
        for (int i = 0; i < 4; i++)
            copy[OFFSET_VERTEX_COUNT + i] = 0xff;
        for (int i = 0; i < 8; i++)
            copy[OFFSET_POSITIONS + i] = (uint8_t)(huge >> (8 * i));
        CHECK(read_bytes(copy, file->size, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
        CHECK(contains(message, "bytes remain"));
        CHECK(contains(message, "mesh 0 'moving quad' positions"));
        free(copy);
    }
    CHECK(read_patched(file, OFFSET_NAME_LENGTH, UINT32_MAX, 4, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
    CHECK(contains(message, "offset 24") && contains(message, "exceeds the limit"));
    CHECK(read_patched(file, OFFSET_FLAGS, 1u << 7, 4, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
    CHECK(contains(message, "unknown flags"));

    CHECK(read_patched(file, 0, 'X', 1, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
    CHECK(contains(message, "offset 0") && contains(message, "bad magic"));
    CHECK(read_patched(file, OFFSET_VERSION, 2, 4, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
    CHECK(contains(message, "offset 8") && contains(message, "version 2"));
    CHECK(read_patched(file, OFFSET_FRAME_COUNT, 0, 4, message, sizeof message) == ANIMRAD_ERROR_FORMAT);
    CHECK(contains(message, "offset 12"));

    /* Values the format allows but the API refuses: the API's message comes through. */
    CHECK(read_patched(file, OFFSET_TRIANGLE_VERTICES + 8, 99, 4, message, sizeof message) ==
          ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(contains(message, "mesh 0 rejected") && contains(message, "moving quad") && contains(message, "99"));

    /* A short message buffer gets a truncated, terminated message. */
    char short_message[8];
    memset(short_message, 'x', sizeof short_message);
    CHECK(read_patched(file, 0, 'X', 1, short_message, sizeof short_message) == ANIMRAD_ERROR_FORMAT);
    CHECK(strlen(short_message) == sizeof short_message - 1);
    /* And no message buffer at all is allowed. */
    CHECK(read_patched(file, 0, 'X', 1, NULL, 0) == ANIMRAD_ERROR_FORMAT);
}

static void test_io_errors(void)
{
    char path[128], message[512];
    animrad_scene *scene = NULL;
    temp_path(path, sizeof path, "missing.animrad");
    CHECK(animrad_scene_read_file(path, &scene, message, sizeof message) == ANIMRAD_ERROR_IO);
    CHECK(scene == NULL && contains(message, "missing.animrad"));
    CHECK(animrad_scene_read_file(temp_dir, &scene, message, sizeof message) == ANIMRAD_ERROR_IO);
    CHECK(contains(message, "not a regular file"));
    CHECK(animrad_scene_read_file(NULL, &scene, message, sizeof message) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_scene_read_file(path, NULL, message, sizeof message) == ANIMRAD_ERROR_INVALID_ARGUMENT);

    CHECK_OK(animrad_scene_create(1, &scene));
    if (!scene)
        return;
    temp_path(path, sizeof path, "no-such-directory/scene.animrad");
    CHECK(animrad_scene_write_file(scene, path) == ANIMRAD_ERROR_IO);
    CHECK(contains(animrad_scene_last_error(scene), "no-such-directory"));
    CHECK(animrad_scene_write_file(scene, NULL) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(animrad_scene_write_file(NULL, path) == ANIMRAD_ERROR_INVALID_ARGUMENT);
    CHECK(directory_entries() == 0);
    animrad_scene_destroy(scene);
}

int main(void)
{
    const char *base = getenv("TMPDIR");
    snprintf(temp_dir, sizeof temp_dir, "%s/animrad-test-XXXXXX", base && strlen(base) < 32 ? base : "/tmp");
    if (!mkdtemp(temp_dir)) {
        perror("mkdtemp");
        return 1;
    }
    test_round_trip();
    bytes file = small_file();
    if (file.size > 0) {
        test_truncations(&file);
        test_corruptions(&file);
    }
    free(file.data);
    test_io_errors();
    rmdir(temp_dir);
    return test_finish("test_scene_file");
}
