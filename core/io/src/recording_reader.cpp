#include "scanstation/io/png_image.hpp"
#include "scanstation/io/recording.hpp"
#include "scanstation/io/sha256.hpp"

namespace scanstation {
namespace fs = std::filesystem;

Result<Recording> Recording::open(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return fail(ErrorCode::NotFound, folder.string() + ": not a recording folder");
  const fs::path manifestPath = folder / "manifest.json";
  auto text = readFile(manifestPath);
  if (!text) return fail(text.error());
  auto manifest = parseManifest(*text, manifestPath.string());
  if (!manifest) return fail(manifest.error());
  // Check that every frame is there and whole now, so that a replay does not fail half-way.
  for (const auto& head : manifest->heads) {
    for (const auto& frame : head.frames) {
      const fs::path file = folder / frame.file;
      const auto size = fs::file_size(file, ec);
      if (ec) return fail(ErrorCode::NotFound, file.string() + ": frame file is missing");
      if (size < frame.bytes)
        return fail(ErrorCode::Corrupt, file.string() + ": truncated (" + std::to_string(size) + " of " +
                                            std::to_string(frame.bytes) + " bytes)");
      if (size > frame.bytes)
        return fail(ErrorCode::Corrupt, file.string() + ": has " + std::to_string(size) + " bytes, the manifest says " +
                                            std::to_string(frame.bytes));
    }
  }
  return Recording(folder, std::move(*manifest));
}

Result<GrayImage> Recording::loadFrame(const HeadRecording& head, std::size_t index) const {
  if (index >= head.frames.size())
    return fail(ErrorCode::InvalidInput, head.headId + ": no frame " + std::to_string(index));
  const FrameRecord& frame = head.frames[index];
  const fs::path file = folder_ / frame.file;
  auto bytes = readFile(file);
  if (!bytes) return fail(bytes.error().code == ErrorCode::NotFound
                              ? Error{ErrorCode::NotFound, file.string() + ": frame file is missing"}
                              : bytes.error());
  const auto data = std::as_bytes(std::span(bytes->data(), bytes->size()));
  if (data.size() != frame.bytes)
    return fail(ErrorCode::Corrupt, file.string() + ": " + (data.size() < frame.bytes ? "truncated (" : "wrong size (") +
                                        std::to_string(data.size()) + " of " + std::to_string(frame.bytes) + " bytes)");
  const std::string actual = sha256Hex(data);
  if (actual != frame.sha256)
    return fail(ErrorCode::Corrupt,
                file.string() + ": checksum mismatch (manifest " + frame.sha256 + ", file " + actual + ")");
  auto image = decodePng(data, file.string());
  if (!image) return fail(image.error());
  if (image->width != head.width || image->height != head.height)
    return fail(ErrorCode::Corrupt, file.string() + ": image is " + std::to_string(image->width) + "x" +
                                        std::to_string(image->height) + ", the head records " +
                                        std::to_string(head.width) + "x" + std::to_string(head.height));
  return image;
}

Status Recording::verify() const {
  for (const auto& head : manifest_.heads) {
    for (std::size_t i = 0; i < head.frames.size(); ++i) {
      if (auto frame = loadFrame(head, i); !frame) return fail(frame.error());
    }
  }
  return {};
}

}  // namespace scanstation
