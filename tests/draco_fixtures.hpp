// draco_fixtures.hpp - Draco streams made directly with libdraco, for the
// cases the profile writer never produces (other methods, attributes,
// metadata): shared by the conformance test and the vector generator.
#ifndef SRMESH_TESTS_DRACO_FIXTURES_HPP
#define SRMESH_TESTS_DRACO_FIXTURES_HPP

#include <memory>
#include <vector>

#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#include "srmesh_encoder.hpp"

namespace fixtures {

// A Draco mesh of m's positions as one attribute of `type`, plus a NORMAL
// attribute (the positions again) when asked.
inline std::unique_ptr<draco::Mesh> to_draco_mesh(const srm::Mesh &m, bool with_normals,
                                                   draco::GeometryAttribute::Type type = draco::GeometryAttribute::POSITION) {
    auto dm = std::make_unique<draco::Mesh>();
    const uint32_t n = static_cast<uint32_t>(m.num_vertices());
    dm->set_num_points(n);
    auto add = [&](draco::GeometryAttribute::Type t) {
        draco::GeometryAttribute ga;
        ga.Init(t, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
        const int a = dm->AddAttribute(ga, true, n);
        for (uint32_t i = 0; i < n; ++i) dm->attribute(a)->SetAttributeValue(draco::AttributeValueIndex(i), &m.positions[3 * i]);
    };
    add(type);
    if (with_normals) add(draco::GeometryAttribute::NORMAL);
    for (size_t f = 0; f < m.num_faces(); ++f)
        dm->AddFace({draco::PointIndex(m.indices[3 * f]), draco::PointIndex(m.indices[3 * f + 1]),
                     draco::PointIndex(m.indices[3 * f + 2])});
    return dm;
}

// libdraco at speed 5 with the given method; bits 0 leaves positions
// unquantized. Throws srm::Error when libdraco refuses.
inline std::vector<uint8_t> libdraco_encode(const draco::Mesh &dm, int method, int bits, bool point_cloud = false) {
    draco::Encoder enc;
    enc.SetEncodingMethod(method);
    enc.SetSpeedOptions(5, 5);
    if (bits > 0) {
        enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
        enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
    }
    draco::EncoderBuffer buf;
    const draco::Status s = point_cloud ? enc.EncodePointCloudToBuffer(dm, &buf) : enc.EncodeMeshToBuffer(dm, &buf);
    if (!s.ok()) throw srm::Error("libdraco: " + s.error_msg_string());
    return std::vector<uint8_t>(buf.data(), buf.data() + buf.size());
}

// Two meshes as one, the second's vertices after the first's.
inline srm::Mesh concat(const srm::Mesh &a, const srm::Mesh &b) {
    srm::Mesh m = a;
    const uint32_t base = static_cast<uint32_t>(a.num_vertices());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    for (uint32_t i : b.indices) m.indices.push_back(i + base);
    return m;
}

}  // namespace fixtures

#endif
