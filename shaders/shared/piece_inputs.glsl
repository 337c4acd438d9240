// The volume piece and the frame constants volumes.frag reads, as flat outputs of volumes.vert.
// Everything a fragment needs that is constant over its hull is computed once per hull vertex
// from the storage buffers and handed down: on lavapipe a storage-buffer read in the fragment stage
// is a per-lane loop (every float of the surface buffer and of the frame block cost about as much
// as a cross product, per fragment), while a flat input is one broadcast. Define
// LIGHTSHAFTS_PIECE_OUTPUTS before including in the vertex stage.
#ifndef LIGHTSHAFTS_PIECE_INPUTS_GLSL
#define LIGHTSHAFTS_PIECE_INPUTS_GLSL

#ifdef LIGHTSHAFTS_PIECE_OUTPUTS
#define LIGHTSHAFTS_PIECE_IO out
#else
#define LIGHTSHAFTS_PIECE_IO in
#endif

// The piece: surface corners relative to the eye (gA), cross-section edges, refraction vectors
// (gT), fluxes, its s-range and the per-piece terms of setUpPiece.
layout(location = 0) flat LIGHTSHAFTS_PIECE_IO vec4 pA0;      // gA[0], s0
layout(location = 1) flat LIGHTSHAFTS_PIECE_IO vec4 pA1;      // gA[1], s1
layout(location = 2) flat LIGHTSHAFTS_PIECE_IO vec4 pA2;      // gA[2], 1 / |E1 x E2|
layout(location = 3) flat LIGHTSHAFTS_PIECE_IO vec4 pT0;      // gT0, the focus regulariser's scale
layout(location = 4) flat LIGHTSHAFTS_PIECE_IO vec4 pT1;      // gT1, the shape step
layout(location = 5) flat LIGHTSHAFTS_PIECE_IO vec4 pT2;      // gT2, render.focus_tolerance
layout(location = 6) flat LIGHTSHAFTS_PIECE_IO vec4 pE1;      // gE1, HG g
layout(location = 7) flat LIGHTSHAFTS_PIECE_IO vec4 pE2;      // gE2, render.max_distance
layout(location = 8) flat LIGHTSHAFTS_PIECE_IO vec4 pF;       // fluxes (level-of-detail scaled), 1 / height
layout(location = 9) flat LIGHTSHAFTS_PIECE_IO vec4 pDpoly;   // cross-section polynomial, 1 / width
// The frame: the camera (pixelRay's terms) and the medium.
layout(location = 10) flat LIGHTSHAFTS_PIECE_IO vec4 pForward;  // forward, tan(fov_x / 2)
layout(location = 11) flat LIGHTSHAFTS_PIECE_IO vec4 pRight;    // right, tan(fov_y / 2)
layout(location = 12) flat LIGHTSHAFTS_PIECE_IO vec4 pUp;         // up, floor depth (0: none)
layout(location = 13) flat LIGHTSHAFTS_PIECE_IO vec4 pSunScatter;  // sun irradiance x scattering, eye height
layout(location = 14) flat LIGHTSHAFTS_PIECE_IO vec3 pExtinction;
layout(location = 15) flat LIGHTSHAFTS_PIECE_IO uvec2 pFlags;   // HullVertexGpu flags, frame.opaqueZero

#endif
