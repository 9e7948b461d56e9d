/* The scene file format (docs/scene-format.md, version 1), shared by its writer
 * (scene_file_write.c) and its reader (scene_file_read.c). */
#ifndef ANIMRAD_SCENE_FILE_H
#define ANIMRAD_SCENE_FILE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "animrad.h"

#define SCENE_FILE_VERSION 1u
#define SCENE_FILE_MAX_NAME 4096u

#define SCENE_FILE_MAGIC "ANIMRAD" /* 8 bytes with its NUL */

enum {
    MESH_POSITIONS_PER_FRAME = 1u << 0,
    MESH_REFLECTANCE_PER_FRAME = 1u << 1,
    MESH_EMISSION_PER_FRAME = 1u << 2,
    MESH_CASTS_NO_SHADOWS = 1u << 3,
    MESH_SHOOTS_UNSHADOWED = 1u << 4,
    MESH_KNOWN_FLAGS = (1u << 5) - 1u
};

enum {
    LIGHT_TRANSFORM_PER_FRAME = 1u << 0,
    LIGHT_INTENSITY_PER_FRAME = 1u << 1,
    LIGHT_CASTS_NO_SHADOWS = 1u << 2,
    LIGHT_KNOWN_FLAGS = (1u << 3) - 1u
};

/* Light type codes, as the first files wrote them: animrad_light_type for point, spot and sun,
 * with a spot dimmed by the cosine to its axis as 1 and a flat spot as 3; a distant set 4 (its
 * record holds its direction count). */
enum {
    FILE_LIGHT_POINT = 0u,
    FILE_LIGHT_SPOT_COSINE = 1u,
    FILE_LIGHT_SUN = 2u,
    FILE_LIGHT_SPOT_FLAT = 3u,
    FILE_LIGHT_DISTANT_SET = 4u
};

/* The number of elements of a per-frame-or-constant array: per_element * count, times
 * frame_count when per_frame. UINT64_MAX when that overflows: no file has room for it. */
static inline uint64_t array_length(uint64_t per_element, uint32_t count, int per_frame, uint32_t frame_count)
{
    uint64_t frames = per_frame ? frame_count : 1u;
    uint64_t length = per_element * count; /* per_element is at most 3: cannot overflow */
    if (frames != 0 && length > UINT64_MAX / frames)
        return UINT64_MAX;
    return length * frames;
}

static inline void errno_text(int error, char *text, size_t capacity)
{
    if (strerror_r(error, text, capacity) != 0)
        snprintf(text, capacity, "error %d", error);
}

static inline void encode_u32(uint8_t *bytes, uint32_t value)
{
    for (int i = 0; i < 4; i++)
        bytes[i] = (uint8_t)(value >> (8 * i));
}

static inline uint32_t decode_u32(const uint8_t *bytes)
{
    return (uint32_t)bytes[0] | (uint32_t)bytes[1] << 8 | (uint32_t)bytes[2] << 16 | (uint32_t)bytes[3] << 24;
}

static inline uint64_t decode_u64(const uint8_t *bytes)
{
    return (uint64_t)decode_u32(bytes) | (uint64_t)decode_u32(bytes + 4) << 32;
}

static inline uint32_t float_bits(float value)
{
    uint32_t bits;
    memcpy(&bits, &value, sizeof bits);
    return bits;
}

/* Returns the code of a failed call. */
#define TRY(expr)                                                                          \
    do {                                                                                   \
        animrad_result try_result_ = (expr);                                               \
        if (try_result_ != ANIMRAD_OK)                                                     \
            return try_result_;                                                            \
    } while (0)

#endif
