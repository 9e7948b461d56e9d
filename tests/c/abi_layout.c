/* Prints the size and every field's offset of every public struct of animrad.h as JSON:
 * {"struct": {"size": N, "fields": {"field": offset, ...}}, ...}. tests/blender/test_abi_layout.py
 * compares it with the ctypes mirrors of addon/native.py, so a field added on one side only fails
 * a test instead of corrupting memory. */
#include <stddef.h>
#include <stdio.h>

#include "animrad.h"

#define FIELD(type, name) {#name, offsetof(type, name)}

typedef struct field {
    const char *name;
    size_t offset;
} field;

static int first = 1;

static void print_struct(const char *name, size_t size, const field *fields, size_t count)
{
    printf("%s\n  \"%s\": {\"size\": %zu, \"fields\": {", first ? "{" : ",", name, size);
    for (size_t i = 0; i < count; i++)
        printf("%s\"%s\": %zu", i ? ", " : "", fields[i].name, fields[i].offset);
    printf("}}");
    first = 0;
}

#define STRUCT(type, ...)                                                                          \
    do {                                                                                           \
        const field fields[] = {__VA_ARGS__};                                                      \
        print_struct(#type, sizeof(type), fields, sizeof fields / sizeof fields[0]);               \
    } while (0)

int main(void)
{
    STRUCT(animrad_mesh_desc, FIELD(animrad_mesh_desc, name), FIELD(animrad_mesh_desc, vertex_count),
           FIELD(animrad_mesh_desc, triangle_count), FIELD(animrad_mesh_desc, corner_count),
           FIELD(animrad_mesh_desc, face_count), FIELD(animrad_mesh_desc, triangle_vertices),
           FIELD(animrad_mesh_desc, triangle_corners), FIELD(animrad_mesh_desc, triangle_faces),
           FIELD(animrad_mesh_desc, positions), FIELD(animrad_mesh_desc, corner_normals),
           FIELD(animrad_mesh_desc, positions_per_frame), FIELD(animrad_mesh_desc, reflectance),
           FIELD(animrad_mesh_desc, reflectance_per_frame), FIELD(animrad_mesh_desc, emission),
           FIELD(animrad_mesh_desc, emission_per_frame), FIELD(animrad_mesh_desc, presence),
           FIELD(animrad_mesh_desc, casts_no_shadows), FIELD(animrad_mesh_desc, shoots_unshadowed));
    STRUCT(animrad_mesh_info, FIELD(animrad_mesh_info, is_static), FIELD(animrad_mesh_info, receiver_count),
           FIELD(animrad_mesh_info, degenerate_triangles), FIELD(animrad_mesh_info, clamped_reflectances));
    STRUCT(animrad_light_desc, FIELD(animrad_light_desc, name), FIELD(animrad_light_desc, type),
           FIELD(animrad_light_desc, position), FIELD(animrad_light_desc, direction),
           FIELD(animrad_light_desc, transform_per_frame), FIELD(animrad_light_desc, intensity),
           FIELD(animrad_light_desc, intensity_per_frame), FIELD(animrad_light_desc, spot_angle),
           FIELD(animrad_light_desc, spot_blend), FIELD(animrad_light_desc, spot_falloff),
           FIELD(animrad_light_desc, direction_count), FIELD(animrad_light_desc, casts_no_shadows));
    STRUCT(animrad_mesh_counts, FIELD(animrad_mesh_counts, vertex_count), FIELD(animrad_mesh_counts, triangle_count),
           FIELD(animrad_mesh_counts, corner_count), FIELD(animrad_mesh_counts, face_count),
           FIELD(animrad_mesh_counts, largest_face_triangles), FIELD(animrad_mesh_counts, positions_per_frame),
           FIELD(animrad_mesh_counts, reflectance_per_frame), FIELD(animrad_mesh_counts, has_emission),
           FIELD(animrad_mesh_counts, emission_per_frame), FIELD(animrad_mesh_counts, has_presence));
    STRUCT(animrad_options, FIELD(animrad_options, struct_size), FIELD(animrad_options, mode),
           FIELD(animrad_options, max_shots), FIELD(animrad_options, tolerance), FIELD(animrad_options, samples),
           FIELD(animrad_options, threads), FIELD(animrad_options, seed), FIELD(animrad_options, patch_faces),
           FIELD(animrad_options, ambient), FIELD(animrad_options, progress),
           FIELD(animrad_options, progress_user_data));
    STRUCT(animrad_stats, FIELD(animrad_stats, struct_size), FIELD(animrad_stats, shots),
           FIELD(animrad_stats, light_shots), FIELD(animrad_stats, rays), FIELD(animrad_stats, dynamic_rays),
           FIELD(animrad_stats, form_factors), FIELD(animrad_stats, residual), FIELD(animrad_stats, seconds_build),
           FIELD(animrad_stats, seconds_bvh), FIELD(animrad_stats, seconds_visibility),
           FIELD(animrad_stats, seconds_form_factors), FIELD(animrad_stats, seconds_bookkeeping),
           FIELD(animrad_stats, seconds_total), FIELD(animrad_stats, frames), FIELD(animrad_stats, receivers),
           FIELD(animrad_stats, faces), FIELD(animrad_stats, threads), FIELD(animrad_stats, cancelled));
    STRUCT(animrad_shot_record, FIELD(animrad_shot_record, shooter), FIELD(animrad_shot_record, frame),
           FIELD(animrad_shot_record, seconds), FIELD(animrad_shot_record, residual),
           FIELD(animrad_shot_record, relative));
    STRUCT(animrad_limits, FIELD(animrad_limits, struct_size), FIELD(animrad_limits, max_frames),
           FIELD(animrad_limits, max_threads), FIELD(animrad_limits, max_patch_faces),
           FIELD(animrad_limits, max_samples), FIELD(animrad_limits, default_samples),
           FIELD(animrad_limits, default_patch_faces), FIELD(animrad_limits, default_tolerance),
           FIELD(animrad_limits, max_reflectance), FIELD(animrad_limits, max_coordinate),
           FIELD(animrad_limits, max_radiance));
    printf("\n}\n");
    return 0;
}
