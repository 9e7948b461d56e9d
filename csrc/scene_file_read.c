/*
 * Reading scene files (docs/scene-format.md). The reader rebuilds the scene through
 * animrad_scene_add_mesh/add_light, so the API's validation covers every value the reader does not
 * check itself, and it treats the file as hostile: every count is compared with what the header
 * counts imply and with the bytes left in the file before anything is allocated.
 */
#define _POSIX_C_SOURCE 200809L

#include "scene_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "util.h"

/* ---------------------------------------------------------------------------------------------
 * Reading
 * ------------------------------------------------------------------------------------------- */

typedef struct file_reader {
    FILE *file;
    const char *path;
    uint64_t size;         /* of the file */
    uint64_t offset;       /* bytes consumed */
    uint64_t field_offset; /* where the field being read starts: messages point there */
    uint32_t frame_count;
    char context[96];      /* "mesh 2 'Cube'": the record being read, for messages */
    char *message;
    size_t message_capacity;
} file_reader;

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static animrad_result read_fail(file_reader *r, animrad_result code, const char *format, ...)
{
    if (!r->message || r->message_capacity == 0)
        return code;
    /* Offsets only once the file is open: before that there is nothing to point into. */
    int prefix = r->file ? snprintf(r->message, r->message_capacity, "scene file '%s', offset %llu: ", r->path,
                                    (unsigned long long)r->field_offset)
                         : snprintf(r->message, r->message_capacity, "scene file '%s': ", r->path);
    if (prefix >= 0 && (size_t)prefix < r->message_capacity) {
        va_list args;
        va_start(args, format);
        vsnprintf(r->message + prefix, r->message_capacity - (size_t)prefix, format, args);
        va_end(args);
    }
    return code;
}

static animrad_result read_raw(file_reader *r, void *bytes, uint64_t size, const char *field)
{
    if (size > r->size - r->offset)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "%s%s%s needs %llu bytes but only %llu remain", r->context,
                         *r->context ? " " : "", field, (unsigned long long)size,
                         (unsigned long long)(r->size - r->offset));
    if (size != 0 && fread(bytes, 1, (size_t)size, r->file) != size) {
        if (ferror(r->file)) {
            char reason[128];
            errno_text(errno, reason, sizeof reason);
            return read_fail(r, ANIMRAD_ERROR_IO, "cannot read %s: %s", field, reason);
        }
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "file shrank while reading %s", field);
    }
    r->offset += size;
    return ANIMRAD_OK;
}

static animrad_result read_u32(file_reader *r, const char *field, uint32_t *out)
{
    uint8_t bytes[4];
    r->field_offset = r->offset;
    TRY(read_raw(r, bytes, sizeof bytes, field));
    *out = decode_u32(bytes);
    return ANIMRAD_OK;
}

static animrad_result read_f32(file_reader *r, const char *field, float *out)
{
    uint32_t bits;
    TRY(read_u32(r, field, &bits));
    memcpy(out, &bits, sizeof *out);
    return ANIMRAD_OK;
}

static animrad_result read_name(file_reader *r, char **out_name)
{
    uint32_t length;
    *out_name = NULL;
    TRY(read_u32(r, "name length", &length));
    if (length > SCENE_FILE_MAX_NAME)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "%s name length %u exceeds the limit of %u", r->context,
                         length, SCENE_FILE_MAX_NAME);
    if (length == 0)
        return ANIMRAD_OK;
    if (length > r->size - r->offset)
        return read_raw(r, NULL, length, "name"); /* reports the truncation */
    char *name = malloc((size_t)length + 1);
    if (!name)
        return read_fail(r, ANIMRAD_ERROR_OUT_OF_MEMORY, "out of memory for a name");
    r->field_offset = r->offset;
    animrad_result result = read_raw(r, name, length, "name");
    name[length] = '\0';
    if (result == ANIMRAD_OK && strlen(name) != length)
        result = read_fail(r, ANIMRAD_ERROR_FORMAT, "%s name contains a NUL byte", r->context);
    if (result != ANIMRAD_OK) {
        free(name);
        return result;
    }
    *out_name = name;
    return ANIMRAD_OK;
}

/* Reads an array's element count and elements into a new allocation (*out stays NULL for an
 * absent optional array, whose count is 0). The count must equal expected_count, which the
 * record's counts and flags determine, and must fit in the rest of the file. */
static animrad_result read_array(file_reader *r, const char *field, size_t element_size, uint64_t expected_count,
                                 int optional, void **out)
{
    uint8_t count_bytes[8];
    *out = NULL;
    r->field_offset = r->offset;
    TRY(read_raw(r, count_bytes, sizeof count_bytes, field));
    uint64_t count = decode_u64(count_bytes);
    if (count == 0 && (optional || expected_count == 0))
        return ANIMRAD_OK;
    if (count != expected_count)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "%s %s has %llu elements; its counts and flags need %llu%s",
                         r->context, field, (unsigned long long)count, (unsigned long long)expected_count,
                         optional ? " (or 0 for none)" : "");
    uint64_t remaining = r->size - r->offset;
    if (count > remaining / element_size)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "%s %s needs %llu elements of %zu bytes but only %llu bytes remain",
                         r->context, field, (unsigned long long)count, element_size,
                         (unsigned long long)remaining);
    size_t size = (size_t)count * element_size; /* <= remaining, so it fits in memory terms */
    uint8_t *bytes = malloc(size);
    if (!bytes)
        return read_fail(r, ANIMRAD_ERROR_OUT_OF_MEMORY, "%s %s: out of memory for %zu bytes", r->context, field,
                         size);
    r->field_offset = r->offset;
    animrad_result result = read_raw(r, bytes, size, field);
    if (result != ANIMRAD_OK) {
        free(bytes);
        return result;
    }
    if (element_size == 4) { /* little-endian file to host order, in place */
        for (size_t i = 0; i < (size_t)count; i++) {
            uint32_t value = decode_u32(bytes + 4 * i);
            memcpy(bytes + 4 * i, &value, sizeof value);
        }
    }
    *out = bytes;
    return ANIMRAD_OK;
}

static void set_context(file_reader *r, const char *kind, uint32_t index, const char *name)
{
    if (name)
        snprintf(r->context, sizeof r->context, "%s %u '%s'", kind, index, name);
    else
        snprintf(r->context, sizeof r->context, "%s %u", kind, index);
}

/* A mesh or light failed the API's validation: the API's message names the element. */
static animrad_result read_rejected(file_reader *r, animrad_scene *scene, animrad_result code, const char *kind,
                                    uint32_t index, uint64_t record_offset)
{
    r->field_offset = record_offset;
    return read_fail(r, code, "%s %u rejected: %s", kind, index, animrad_scene_last_error(scene));
}

typedef struct mesh_arrays {
    char *name;
    void *triangle_vertices, *triangle_corners, *triangle_faces;
    void *positions, *corner_normals, *reflectance, *emission, *presence;
} mesh_arrays;

static void mesh_arrays_free(mesh_arrays *a)
{
    free(a->name);
    free(a->triangle_vertices);
    free(a->triangle_corners);
    free(a->triangle_faces);
    free(a->positions);
    free(a->corner_normals);
    free(a->reflectance);
    free(a->emission);
    free(a->presence);
}

static animrad_result read_mesh_arrays(file_reader *r, uint32_t index, animrad_mesh_desc *m, mesh_arrays *a)
{
    uint32_t flags, frames = r->frame_count;
    TRY(read_name(r, &a->name));
    m->name = a->name;
    set_context(r, "mesh", index, a->name);
    TRY(read_u32(r, "vertex count", &m->vertex_count));
    TRY(read_u32(r, "triangle count", &m->triangle_count));
    TRY(read_u32(r, "corner count", &m->corner_count));
    TRY(read_u32(r, "face count", &m->face_count));
    TRY(read_u32(r, "flags", &flags));
    if (flags & ~(uint32_t)MESH_KNOWN_FLAGS)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "%s has unknown flags 0x%x", r->context, flags);
    m->positions_per_frame = (flags & MESH_POSITIONS_PER_FRAME) != 0;
    m->reflectance_per_frame = (flags & MESH_REFLECTANCE_PER_FRAME) != 0;
    m->emission_per_frame = (flags & MESH_EMISSION_PER_FRAME) != 0;
    m->casts_no_shadows = (flags & MESH_CASTS_NO_SHADOWS) != 0;
    m->shoots_unshadowed = (flags & MESH_SHOOTS_UNSHADOWED) != 0;
    uint64_t triangles = m->triangle_count;
    TRY(read_array(r, "triangle_vertices", 4, 3 * triangles, 0, &a->triangle_vertices));
    TRY(read_array(r, "triangle_corners", 4, 3 * triangles, 0, &a->triangle_corners));
    TRY(read_array(r, "triangle_faces", 4, triangles, 0, &a->triangle_faces));
    TRY(read_array(r, "positions", 4, array_length(3, m->vertex_count, m->positions_per_frame, frames), 0,
                   &a->positions));
    TRY(read_array(r, "corner_normals", 4, array_length(3, m->corner_count, m->positions_per_frame, frames), 0,
                   &a->corner_normals));
    TRY(read_array(r, "reflectance", 4, array_length(3, m->face_count, m->reflectance_per_frame, frames), 0,
                   &a->reflectance));
    TRY(read_array(r, "emission", 4, array_length(3, m->face_count, m->emission_per_frame, frames), 1,
                   &a->emission));
    TRY(read_array(r, "presence", 1, frames, 1, &a->presence));
    m->triangle_vertices = a->triangle_vertices;
    m->triangle_corners = a->triangle_corners;
    m->triangle_faces = a->triangle_faces;
    m->positions = a->positions;
    m->corner_normals = a->corner_normals;
    m->reflectance = a->reflectance;
    m->emission = a->emission;
    m->presence = a->presence;
    return ANIMRAD_OK;
}

typedef struct light_arrays {
    char *name;
    void *position, *direction, *intensity;
} light_arrays;

static void light_arrays_free(light_arrays *a)
{
    free(a->name);
    free(a->position);
    free(a->direction);
    free(a->intensity);
}

static animrad_result read_light_arrays(file_reader *r, uint32_t index, animrad_light_desc *l, light_arrays *a)
{
    uint32_t type, flags;
    TRY(read_name(r, &a->name));
    l->name = a->name;
    set_context(r, "light", index, a->name);
    TRY(read_u32(r, "type", &type));
    if (type > FILE_LIGHT_DISTANT_SET)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "%s has unknown type %u", r->context, type);
    l->type = type == FILE_LIGHT_POINT            ? ANIMRAD_LIGHT_POINT
              : type == FILE_LIGHT_SUN            ? ANIMRAD_LIGHT_SUN
              : type == FILE_LIGHT_DISTANT_SET    ? ANIMRAD_LIGHT_DISTANT_SET
                                                  : ANIMRAD_LIGHT_SPOT;
    l->spot_falloff = type == FILE_LIGHT_SPOT_COSINE ? ANIMRAD_SPOT_FALLOFF_COSINE : ANIMRAD_SPOT_FALLOFF_NONE;
    TRY(read_u32(r, "flags", &flags));
    if (flags & ~(uint32_t)LIGHT_KNOWN_FLAGS)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "%s has unknown flags 0x%x", r->context, flags);
    l->transform_per_frame = (flags & LIGHT_TRANSFORM_PER_FRAME) != 0;
    l->intensity_per_frame = (flags & LIGHT_INTENSITY_PER_FRAME) != 0;
    l->casts_no_shadows = (flags & LIGHT_CASTS_NO_SHADOWS) != 0;
    TRY(read_f32(r, "spot angle", &l->spot_angle));
    TRY(read_f32(r, "spot blend", &l->spot_blend));
    l->direction_count = 0;
    if (type == FILE_LIGHT_DISTANT_SET)
        TRY(read_u32(r, "direction count", &l->direction_count));
    uint32_t directions = animrad_light_directions(l);
    uint64_t transform_length = array_length(3, directions, l->transform_per_frame, r->frame_count);
    TRY(read_array(r, "position", 4, transform_length, 1, &a->position));
    TRY(read_array(r, "direction", 4, transform_length, 1, &a->direction));
    TRY(read_array(r, "intensity", 4, array_length(3, directions, l->intensity_per_frame, r->frame_count), 0,
                   &a->intensity));
    l->position = a->position;
    l->direction = a->direction;
    l->intensity = a->intensity;
    return ANIMRAD_OK;
}

/* One mesh or light record, added to the scene through the API (a refusal names the record). */
static animrad_result read_record(file_reader *r, animrad_scene *scene, uint32_t index, bool is_light)
{
    animrad_mesh_desc m;
    mesh_arrays mesh_data;
    animrad_light_desc l;
    light_arrays light_data;
    memset(&m, 0, sizeof m);
    memset(&mesh_data, 0, sizeof mesh_data);
    memset(&l, 0, sizeof l);
    memset(&light_data, 0, sizeof light_data);
    const char *kind = is_light ? "light" : "mesh";
    uint64_t record_offset = r->offset;
    set_context(r, kind, index, NULL);
    animrad_result result =
        is_light ? read_light_arrays(r, index, &l, &light_data) : read_mesh_arrays(r, index, &m, &mesh_data);
    if (result == ANIMRAD_OK) {
        result = is_light ? animrad_scene_add_light(scene, &l, NULL) : animrad_scene_add_mesh(scene, &m, NULL);
        if (result != ANIMRAD_OK)
            result = read_rejected(r, scene, result, kind, index, record_offset);
    }
    mesh_arrays_free(&mesh_data);
    light_arrays_free(&light_data);
    return result;
}

/* Header and records; *scene is created once the header is valid. */
static animrad_result read_scene(file_reader *r, animrad_scene **scene)
{
    uint8_t magic[sizeof SCENE_FILE_MAGIC];
    uint32_t version, mesh_count, light_count;
    r->field_offset = 0;
    TRY(read_raw(r, magic, sizeof magic, "magic"));
    if (memcmp(magic, SCENE_FILE_MAGIC, sizeof magic) != 0)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "not an animrad scene file (bad magic)");
    TRY(read_u32(r, "format version", &version));
    if (version != SCENE_FILE_VERSION)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "format version %u; this library reads version %u", version,
                         SCENE_FILE_VERSION);
    TRY(read_u32(r, "frame count", &r->frame_count));
    if (r->frame_count < 1 || r->frame_count > ANIMRAD_MAX_FRAMES)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "frame count %u outside 1..%u", r->frame_count,
                         ANIMRAD_MAX_FRAMES);
    TRY(read_u32(r, "mesh count", &mesh_count));
    TRY(read_u32(r, "light count", &light_count));
    animrad_result result = animrad_scene_create(r->frame_count, scene);
    if (result != ANIMRAD_OK)
        return read_fail(r, result, "cannot create a scene of %u frames: %s", r->frame_count,
                         animrad_result_string(result));
    for (uint32_t i = 0; i < mesh_count; i++)
        TRY(read_record(r, *scene, i, false));
    for (uint32_t i = 0; i < light_count; i++)
        TRY(read_record(r, *scene, i, true));
    r->context[0] = '\0';
    r->field_offset = r->offset;
    if (r->offset != r->size)
        return read_fail(r, ANIMRAD_ERROR_FORMAT, "trailing data (%llu bytes) after the last record",
                         (unsigned long long)(r->size - r->offset));
    return ANIMRAD_OK;
}

animrad_result animrad_scene_read_file(const char *path, animrad_scene **out_scene, char *error_message,
                                       size_t error_capacity)
{
    file_reader r;
    memset(&r, 0, sizeof r);
    r.path = path ? path : "(null)";
    r.message = error_message;
    r.message_capacity = error_capacity;
    if (error_message && error_capacity > 0)
        error_message[0] = '\0';
    if (out_scene)
        *out_scene = NULL;
    if (!out_scene || !path)
        return read_fail(&r, ANIMRAD_ERROR_INVALID_ARGUMENT, "animrad_scene_read_file: %s is NULL",
                         out_scene ? "path" : "out_scene");

    /* Opened without blocking and checked before reading: a named pipe or a device would
     * otherwise wait forever (and freeze the application). */
    int descriptor = open(path, O_RDONLY | O_NONBLOCK);
    struct stat status;
    int error = descriptor < 0 ? errno : fstat(descriptor, &status) != 0 ? errno : 0;
    if (!error && S_ISREG(status.st_mode)) {
        r.file = fdopen(descriptor, "rb");
        if (!r.file)
            error = errno;
    }
    if (!r.file && descriptor >= 0)
        close(descriptor);
    if (error || !r.file) {
        char reason[128];
        if (error)
            errno_text(error, reason, sizeof reason);
        else
            snprintf(reason, sizeof reason, "not a regular file");
        if (r.file)
            fclose(r.file);
        r.file = NULL;
        return read_fail(&r, ANIMRAD_ERROR_IO, "cannot open: %s", reason);
    }
    r.size = (uint64_t)status.st_size;

    animrad_scene *scene = NULL;
    animrad_result result = read_scene(&r, &scene);
    fclose(r.file);
    if (result != ANIMRAD_OK) {
        animrad_scene_destroy(scene);
        return result;
    }
    *out_scene = scene;
    return ANIMRAD_OK;
}
