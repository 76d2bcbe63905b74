// Integer hashing, written once for GLSL and C++ (src/gv/hash.hpp includes this file inside
// namespace gv): procedural producers and their CPU references must draw the same numbers.
#ifndef GV_HASH_GLSL
#define GV_HASH_GLSL

#ifdef __cplusplus
#define GV_HASH_FUNC inline
#else
#define GV_HASH_FUNC
#endif

// Public: Chris Wellons' lowbias32 finaliser: full avalanche, five cheap operations.
GV_HASH_FUNC uint gv_hash(uint x) {
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

#undef GV_HASH_FUNC

#endif // GV_HASH_GLSL
