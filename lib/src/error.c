/* error.c - names of the error codes (srm_error_string). */
#include "../srmesh.h"

#ifdef SRM_STRIP_ERROR_STRINGS
#define T(s) ""
#else
#define T(s) s
#endif

const char *srm_error_string(srm_error err)
{
    switch (err) {
    case SRM_OK: return T("no error");
    case SRM_E_TRUNCATED: return T("input ends inside a field it must hold");
    case SRM_E_CORRUPT: return T("corrupt input: a field holds an impossible value");
    case SRM_E_TRAILING_BYTES: return T("bytes remain after a complete stream");
    case SRM_E_WORKSPACE_TOO_SMALL: return T("workspace smaller than the size query asks for");
    case SRM_E_INVALID_ARGUMENT: return T("invalid argument");
    case SRM_E_LIMIT: return T("valid input beyond a limit of this implementation");
    case SRM_E_DRACO_MAGIC: return T("not a Draco stream (no \"DRACO\" magic)");
    case SRM_E_DRACO_VERSION: return T("unsupported Draco bitstream version (the profile needs 2.2)");
    case SRM_E_DRACO_GEOMETRY: return T("unsupported Draco geometry: a point cloud, not a triangle mesh");
    case SRM_E_DRACO_METHOD: return T("unsupported Draco connectivity method or edgebreaker traversal");
    case SRM_E_DRACO_METADATA: return T("unsupported Draco feature: metadata");
    case SRM_E_DRACO_ATTRIBUTES: return T("unsupported Draco attributes: the profile needs exactly one");
    case SRM_E_DRACO_ATTRIBUTE_TYPE: return T("unsupported Draco attribute: not POSITION float32 x 3");
    case SRM_E_DRACO_ATTRIBUTE_CODING: return T("unsupported Draco attribute coding: positions not quantized");
    case SRM_E_DRACO_PREDICTION: return T("unsupported Draco prediction scheme for this connectivity method");
    case SRM_E_DRACO_TRANSFORM: return T("unsupported Draco prediction transform (the profile needs wrap)");
    case SRM_E_DRACO_QUANTIZATION: return T("unsupported Draco quantization: bits outside 8..20");
    case SRM_E_MAGIC: return T("not an srmesh container (bad magic)");
    case SRM_E_VERSION: return T("unsupported container or base-mesh profile version");
    case SRM_E_CRC: return T("CRC-32 mismatch: the header, base mesh or index is damaged");
    case SRM_E_CHUNK_ORDER: return T("bytes fed are not whole chunks that come next for their trees");
    case SRM_E_BASE_TOPOLOGY: return T("base mesh is not an oriented 2-manifold");
    }
    return T("unknown error code");
}
