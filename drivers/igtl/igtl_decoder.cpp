#include "drivers/igtl/igtl_decoder.hpp"

#include <Eigen/Dense>

#include <igtlMessageHeader.h>
#include <igtlPositionMessage.h>
#include <igtlTrackingDataMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_position.h>
#include <igtl_tdata.h>
#include <igtl_transform.h>

#include <cmath>
#include <cstring>

namespace ema::drivers::igtl {
namespace {

/// The header version this library (OpenIGTLink 1.11, protocol 2) writes and reads.
constexpr std::uint16_t kHeaderVersion = 1;

bool body_size_fits(MessageKind kind, std::uint64_t n) {
  switch (kind) {
    case MessageKind::kTransform: return n == IGTL_TRANSFORM_SIZE;
    case MessageKind::kPosition:
      // The full layout only (position and quaternion, what 3D Slicer sends): the library's 1.11 pack of
      // the 12-byte layout writes past its buffer, so its shorter layouts are not trusted with input.
      return n == IGTL_POSITION_MESSAGE_DEFAULT_SIZE;
    case MessageKind::kTrackingData:
      return n > 0 && n % IGTL_TDATA_ELEMENT_SIZE == 0 &&
             n / IGTL_TDATA_ELEMENT_SIZE <= static_cast<std::uint64_t>(kMaxTdataElements);
  }
  return false;
}

/// The rotation and translation of a 4x4 from the library (row-major float[4][4]).
IgtlError pose_from_matrix(::igtl::Matrix4x4& m, Eigen::Vector3d& position) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = static_cast<double>(m[i][j]);
    position(i) = static_cast<double>(m[i][3]);
  }
  if (!r.allFinite() || !position.allFinite()) return IgtlError::kNonFinite;
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > kRigidTolerance || std::abs(r.determinant() - 1.0) > kRigidTolerance)
    return IgtlError::kNonRigid;
  return IgtlError::kNone;
}

}  // namespace

const char* type_name(MessageKind k) {
  switch (k) {
    case MessageKind::kTransform: return "TRANSFORM";
    case MessageKind::kPosition: return "POSITION";
    case MessageKind::kTrackingData: return "TDATA";
  }
  return "?";
}

const char* to_string(IgtlError e) {
  switch (e) {
    case IgtlError::kNone: return "none";
    case IgtlError::kWrongVersion: return "wrong header version";
    case IgtlError::kWrongType: return "wrong message type";
    case IgtlError::kWrongDevice: return "wrong device name";
    case IgtlError::kWrongBodySize: return "body size disagrees with the header or the type";
    case IgtlError::kTooLarge: return "body too large";
    case IgtlError::kWrongCrc: return "CRC mismatch";
    case IgtlError::kNoElement: return "no such TDATA element";
    case IgtlError::kNonFinite: return "non-finite pose";
    case IgtlError::kNonRigid: return "non-rigid transform";
  }
  return "?";
}

std::int64_t timestamp_to_ns(std::uint64_t fixed_point) {
  const auto seconds = static_cast<std::int64_t>(fixed_point >> 32);
  const std::uint64_t fraction = fixed_point & 0xFFFFFFFFULL;
  // fraction / 2^32 s, rounded to the nearest nanosecond (fits: 2^32 * 1e9 < 2^63).
  const auto ns = static_cast<std::int64_t>((fraction * 1'000'000'000ULL + (1ULL << 31)) >> 32);
  return seconds * 1'000'000'000 + ns;
}

struct IgtlDecoder::Impl {
  DecoderOptions options;
  ::igtl::MessageHeader::Pointer header = ::igtl::MessageHeader::New();
  ::igtl::TransformMessage::Pointer transform = ::igtl::TransformMessage::New();
  ::igtl::PositionMessage::Pointer position = ::igtl::PositionMessage::New();
  ::igtl::TrackingDataMessage::Pointer tdata = ::igtl::TrackingDataMessage::New();
  ::igtl::TrackingDataElement::Pointer element = ::igtl::TrackingDataElement::New();
  bool header_ok = false;
  std::uint64_t body_bytes = 0;
  std::uint64_t timestamp = 0;
};

IgtlDecoder::IgtlDecoder(const DecoderOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}

IgtlDecoder::~IgtlDecoder() = default;

HeaderCheck IgtlDecoder::check_header(std::span<const std::uint8_t, kHeaderBytes> bytes) {
  Impl& d = *impl_;
  d.header_ok = false;
  d.header->InitPack();
  std::memcpy(d.header->GetPackPointer(), bytes.data(), kHeaderBytes);
  d.header->Unpack();
  HeaderCheck c;
  // The body size is read from the raw header (big-endian uint64 at byte 42): the library returns it as an
  // int, which a hostile 64-bit value would overflow.
  for (std::size_t i = 42; i < 50; ++i) c.body_bytes = (c.body_bytes << 8) | bytes[i];
  const std::uint16_t version = static_cast<std::uint16_t>((bytes[0] << 8) | bytes[1]);
  if (c.body_bytes > kMaxBodyBytes) {
    c.error = IgtlError::kTooLarge;
  } else if (version != kHeaderVersion) {
    c.error = IgtlError::kWrongVersion;
  } else if (std::strcmp(d.header->GetDeviceType(), type_name(d.options.kind)) != 0) {
    c.error = IgtlError::kWrongType;
  } else if (!d.options.device.empty() && d.options.device != d.header->GetDeviceName()) {
    c.error = IgtlError::kWrongDevice;
  } else if (!body_size_fits(d.options.kind, c.body_bytes)) {
    c.error = IgtlError::kWrongBodySize;
  }
  if (c.error == IgtlError::kNone) {
    unsigned int sec = 0, frac = 0;
    d.header->GetTimeStamp(&sec, &frac);
    d.timestamp = (static_cast<std::uint64_t>(sec) << 32) | frac;
    d.body_bytes = c.body_bytes;
    d.header_ok = true;
  }
  return c;
}

DecodedMessage IgtlDecoder::decode_body(std::span<const std::uint8_t> body) {
  Impl& d = *impl_;
  DecodedMessage out;
  if (!d.header_ok || body.size() != d.body_bytes) {
    out.error = IgtlError::kWrongBodySize;
    return out;
  }
  d.header_ok = false;
  out.pose.timestamp = d.timestamp;
  out.pose.timestamp_ns = timestamp_to_ns(d.timestamp);
  // The library's message of the configured type takes the header, its body buffer the bytes, and
  // Unpack(1) checks the CRC: without UNPACK_BODY in the result the body is not used.
  // A fresh library message per body: the library's header copy into a reused message keeps buffers of
  // the previous one (this runs on the receiver thread, where allocating is allowed).
  ::igtl::MessageBase* msg = nullptr;
  switch (d.options.kind) {
    case MessageKind::kTransform: msg = (d.transform = ::igtl::TransformMessage::New()).GetPointer(); break;
    case MessageKind::kPosition: msg = (d.position = ::igtl::PositionMessage::New()).GetPointer(); break;
    case MessageKind::kTrackingData: msg = (d.tdata = ::igtl::TrackingDataMessage::New()).GetPointer(); break;
  }
  if (msg == nullptr) {  // the library's New() never returns null; the guard makes that visible
    out.error = IgtlError::kWrongType;
    return out;
  }
  msg->SetMessageHeader(d.header);
  msg->AllocatePack();
  if (static_cast<std::size_t>(msg->GetPackBodySize()) != body.size()) {
    out.error = IgtlError::kWrongBodySize;
    return out;
  }
  std::memcpy(msg->GetPackBodyPointer(), body.data(), body.size());
  if ((msg->Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY) == 0) {
    out.error = IgtlError::kWrongCrc;
    return out;
  }
  switch (d.options.kind) {
    case MessageKind::kTransform: {
      ::igtl::Matrix4x4 m;
      d.transform->GetMatrix(m);
      out.error = pose_from_matrix(m, out.pose.position);
      break;
    }
    case MessageKind::kPosition: {
      float p[3] = {0, 0, 0};
      float q[4] = {0, 0, 0, 1};
      d.position->GetPosition(p);
      d.position->GetQuaternion(q);
      out.pose.position = Eigen::Map<const Eigen::Vector3f>(p).cast<double>();
      const double qn = Eigen::Map<const Eigen::Vector4f>(q).cast<double>().norm();
      if (!out.pose.position.allFinite() || !std::isfinite(qn)) {
        out.error = IgtlError::kNonFinite;
      } else if (std::abs(qn - 1.0) > kRigidTolerance) {
        out.error = IgtlError::kNonRigid;  // a quaternion that is not a rotation
      }
      break;
    }
    case MessageKind::kTrackingData: {
      const int n = d.tdata->GetNumberOfTrackingDataElements();
      out.error = IgtlError::kNoElement;
      for (int i = 0; i < n; ++i) {
        d.tdata->GetTrackingDataElement(i, d.element);
        if (!d.options.element.empty() && d.options.element != d.element->GetName()) continue;
        ::igtl::Matrix4x4 m;
        d.element->GetMatrix(m);
        out.error = pose_from_matrix(m, out.pose.position);
        break;
      }
      break;
    }
  }
  if (out.error == IgtlError::kNonFinite) out.pose.position.setConstant(std::nan(""));
  return out;
}

DecodedMessage IgtlDecoder::decode(std::span<const std::uint8_t> message) {
  DecodedMessage out;
  if (message.size() < kHeaderBytes) {
    out.error = IgtlError::kWrongBodySize;
    return out;
  }
  const HeaderCheck h = check_header(message.first<kHeaderBytes>());
  if (h.error != IgtlError::kNone) {
    out.error = h.error;
    return out;
  }
  return decode_body(message.subspan(kHeaderBytes));
}

}  // namespace ema::drivers::igtl
