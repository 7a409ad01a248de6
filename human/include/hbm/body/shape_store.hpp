// The skin's shape fit of a body size (hbm/body/shape.hpp) through a store of fits, so that a new
// process does not fit again what was fitted before (issue 23: the two fits of a body, its own
// and its sex's neck reference body's, are half of the model's construction).
//
// A fit is a deterministic function of the skin and anthropometry data and of its inputs (the
// body size, the neck's target length). It is taken, in this order, from a process-wide cache,
// from the model data's own store (ModelData::root / "shape_fits", which the FMU ships in
// resources/ for the presets, and which the data's fingerprint leaves out), or computed (and then
// written to the store of the options, if given). A store file is JSON, one per fit:
//   {"format": "hbm.shape_fit", "version": 1, "key": "<16 hex digits>", "size": {"sex", "stature"
//    (m), "mass" (kg), "sitting_height_ratio" (1)}, "neck_length" (m, null: the mesh's own),
//    "targets": {name: weight}, "parameters": [u0..u11], "measures": [{"name", "target_of",
//    "target", "achieved"}], "scale", "rms_residual", "iterations"}
// with every number written to round trip exactly, so that a stored fit is the computed one bit
// for bit (for the same build). The key hashes the data's fingerprint and the inputs' bits; a
// file whose key, format or contents do not fit is passed over (and the fit computed).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/body/model_data.hpp"
#include "hbm/body/shape.hpp"

namespace hbm::body {

// ShapeFitOptions: hbm/body/shape.hpp.

/// The skin's fit to `size` with the neck's length to neck_length_target (what build_human
/// uses), through the cache and the stores (see the header): also the fit of the sex's neck
/// reference body, which the target needs.
ShapeFit body_shape_fit(const ModelData& md, const anthropometry::BodySize& size,
                        const ShapeFitOptions& options = {});

/// m, neck_length_target (hbm/body/shape.hpp) with the reference body's fit through the stores.
double stored_neck_length_target(const ModelData& md, const anthropometry::BodySize& size,
                                 const ShapeFitOptions& options = {});

/// The volume integrals of build_human for `size` (per segment: cells, first and second
/// moments, flattened; then the volume) from the cache or the model data's store: false if
/// neither has them (or options.reuse is false).
bool read_volume_integrals(const ModelData& md, const anthropometry::BodySize& size,
                           std::vector<double>& values, const ShapeFitOptions& options);
/// Puts them in the cache, and in options.write if given.
void store_volume_integrals(const ModelData& md, const anthropometry::BodySize& size,
                            const std::vector<double>& values, const ShapeFitOptions& options);

/// The number of fits computed (not found in the cache or a store) in this process so far.
long shape_fits_computed();

/// Empties the process-wide cache of fits (for tests of the stores).
void clear_shape_fit_cache();

/// The store file name of a fit: 16 lower-case hexadecimal digits of its key and ".json".
std::string shape_fit_file_name(const ModelData& md, const anthropometry::BodySize& size,
                                double neck_length);

}  // namespace hbm::body
