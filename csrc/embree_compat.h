/*
 * The few Embree calls visibility.c makes, for Embree 3 (Debian 12) and Embree 4 (Debian 13) alike.
 * CMake (cmake/animrad_embree.cmake) defines ANIMRAD_EMBREE_MAJOR for the Embree it links, so the
 * header always matches the library. What differs between the two APIs here:
 * - Embree 3 hands an RTCIntersectContext to the query; Embree 4 takes the query options in
 *   RTCOccludedArguments, which point to its RTCRayQueryContext.
 * - The coherent-rays hint moved from the context flags to the arguments' flags.
 * - rtcIntersect1 and rtcIntersect16 take the context before the rays in Embree 3, arguments after
 *   them in Embree 4.
 * Ray packets are in the default feature mask of Embree 4's arguments.
 */
#ifndef ANIMRAD_EMBREE_COMPAT_H
#define ANIMRAD_EMBREE_COMPAT_H

#if ANIMRAD_EMBREE_MAJOR == 4
#include <embree4/rtcore.h>
#elif ANIMRAD_EMBREE_MAJOR == 3
#include <embree3/rtcore.h>
#else
#error "ANIMRAD_EMBREE_MAJOR must be 3 or 4 (set by cmake/animrad_embree.cmake)"
#endif

/* What an occlusion query passes to Embree. */
typedef struct embree_query {
#if ANIMRAD_EMBREE_MAJOR == 4
    struct RTCRayQueryContext context;
    struct RTCOccludedArguments arguments;
#else
    struct RTCIntersectContext context;
#endif
} embree_query;

/* Coherent: the packet's rays share an origin and aim at one patch. */
static inline void embree_query_init_coherent(embree_query *query)
{
#if ANIMRAD_EMBREE_MAJOR == 4
    rtcInitRayQueryContext(&query->context);
    rtcInitOccludedArguments(&query->arguments);
    query->arguments.flags = RTC_RAY_QUERY_FLAG_COHERENT;
    query->arguments.context = &query->context;
#else
    rtcInitIntersectContext(&query->context);
    query->context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
#endif
}

static inline void embree_occluded16(const int *valid, RTCScene scene, embree_query *query, struct RTCRay16 *rays)
{
#if ANIMRAD_EMBREE_MAJOR == 4
    rtcOccluded16(valid, scene, rays, &query->arguments);
#else
    rtcOccluded16(valid, scene, &query->context, rays);
#endif
}

/* The first hits of a packet of rays (the valid lanes; geomID RTC_INVALID_GEOMETRY_ID: none). */
static inline void embree_intersect16(const int *valid, RTCScene scene, struct RTCRayHit16 *rayhits)
{
#if ANIMRAD_EMBREE_MAJOR == 4
    rtcIntersect16(valid, scene, rayhits, NULL);
#else
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect16(valid, scene, &context, rayhits);
#endif
}

/* The first hit of one ray (rayhit's hit fields are written; geomID RTC_INVALID_GEOMETRY_ID: none). */
static inline void embree_intersect1(RTCScene scene, struct RTCRayHit *rayhit)
{
#if ANIMRAD_EMBREE_MAJOR == 4
    rtcIntersect1(scene, rayhit, NULL);
#else
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(scene, &context, rayhit);
#endif
}

#endif
