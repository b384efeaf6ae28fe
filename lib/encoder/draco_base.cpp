// draco_base.cpp - writing the base-mesh profile with libdraco, and
// libdraco's own decode of it (the reference the C99 decoder must match).
#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#include "mesh_internal.hpp"

namespace srm {

std::vector<uint8_t> encode_draco(const Mesh &mesh, const DracoOptions &o) {
    using P = DracoOptions::Prediction;
    const bool eb = o.method == DracoOptions::Method::edgebreaker;
    if (o.quantization_bits < 8 || o.quantization_bits > 20)
        throw Error("quantization bits must be 8..20 (got " + std::to_string(o.quantization_bits) + ")", ErrorCode::bad_option);
    if (o.speed < 0 || o.speed > 10) throw Error("libdraco speed must be 0..10", ErrorCode::bad_option);
    if (!eb && (o.prediction == P::parallelogram || o.prediction == P::multi_parallelogram))
        throw Error("parallelogram predictions need the edgebreaker method", ErrorCode::bad_option);
    draco::Mesh dm;
    const uint32_t n = static_cast<uint32_t>(mesh.num_vertices());
    dm.set_num_points(n);
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 3 * sizeof(float), 0);
    const int att = dm.AddAttribute(ga, true, n);
    for (uint32_t i = 0; i < n; ++i)
        dm.attribute(att)->SetAttributeValue(draco::AttributeValueIndex(i), &mesh.positions[3 * i]);
    for (size_t f = 0; f < mesh.num_faces(); ++f) {
        draco::Mesh::Face face;
        for (int j = 0; j < 3; ++j) face[j] = draco::PointIndex(mesh.indices[3 * f + j]);
        dm.AddFace(face);
    }
    draco::Encoder enc;
    enc.SetEncodingMethod(eb ? draco::MESH_EDGEBREAKER_ENCODING : draco::MESH_SEQUENTIAL_ENCODING);
    enc.SetSpeedOptions(o.speed, o.speed);
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, o.quantization_bits);
    const draco::PredictionSchemeMethod pm = o.prediction == P::none           ? draco::PREDICTION_NONE
                                             : o.prediction == P::difference    ? draco::PREDICTION_DIFFERENCE
                                             : o.prediction == P::parallelogram ? draco::MESH_PREDICTION_PARALLELOGRAM
                                                                                : draco::MESH_PREDICTION_CONSTRAINED_MULTI_PARALLELOGRAM;
    const draco::Status ps = enc.SetAttributePredictionScheme(draco::GeometryAttribute::POSITION, pm);
    if (!ps.ok()) throw Error("libdraco refused the prediction scheme: " + ps.error_msg_string());
    if (eb) {
        // libdraco 1.5.5 ignores the encoding submethod; it picks the
        // traversal from this global option, and without it from the speed
        // (valence below 5, standard for fewer than 1000 faces).
        enc.options().SetGlobalInt("edgebreaker_method", o.traversal == DracoOptions::Traversal::valence
                                                            ? draco::MESH_EDGEBREAKER_VALENCE_ENCODING
                                                            : draco::MESH_EDGEBREAKER_STANDARD_ENCODING);
    } else {
        enc.options().SetGlobalBool("compress_connectivity", o.compress_connectivity);
    }
    // libdraco reads this one as a global option, not per attribute.
    enc.options().SetGlobalBool("use_built_in_attribute_compression", o.entropy_code_positions);
    draco::EncoderBuffer buf;
    const draco::Status s = enc.EncodeMeshToBuffer(dm, &buf);
    if (!s.ok()) throw Error("libdraco cannot encode the base mesh: " + s.error_msg_string());
    return std::vector<uint8_t>(buf.data(), buf.data() + buf.size());
}

DracoReference decode_draco_reference(const std::vector<uint8_t> &stream) {
    DracoReference ref;
    for (int pass = 0; pass < 2; ++pass) {
        draco::DecoderBuffer buf;
        buf.Init(reinterpret_cast<const char *>(stream.data()), stream.size());
        draco::Decoder dec;
        if (pass == 0) dec.SetSkipAttributeTransform(draco::GeometryAttribute::POSITION);
        auto res = dec.DecodeMeshFromBuffer(&buf);
        if (!res.ok()) throw Error("libdraco cannot decode: " + res.status().error_msg_string());
        const draco::Mesh &dm = *res.value();
        const draco::PointAttribute *pa = dm.GetNamedAttribute(draco::GeometryAttribute::POSITION);
        if (!pa) throw Error("libdraco decoded no POSITION");
        if (pass == 0) {
            ref.grid.resize(3 * static_cast<size_t>(dm.num_points()));
            for (draco::PointIndex p(0); p < dm.num_points(); ++p)
                pa->GetMappedValue(p, &ref.grid[3 * p.value()]);
            for (draco::FaceIndex f(0); f < dm.num_faces(); ++f)
                for (int j = 0; j < 3; ++j) ref.indices.push_back(dm.face(f)[j].value());
        } else {
            ref.positions.resize(3 * static_cast<size_t>(dm.num_points()));
            for (draco::PointIndex p(0); p < dm.num_points(); ++p)
                pa->GetMappedValue(p, &ref.positions[3 * p.value()]);
        }
    }
    return ref;
}

}  // namespace srm
