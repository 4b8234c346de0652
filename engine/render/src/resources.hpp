#pragma once
// Buffers, images and samplers, each made from a description and returned as an owner. Memory is
// chosen by intent (MemoryDomain), not by property flags: device-local for what only the GPU
// reads, host-visible and coherent for what the CPU writes each frame, host-cached for readback.

#include "device.hpp"

#include <engine/assets/gltf_model.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace engine::render {

enum class MemoryDomain { device, upload, readback };

/// A buffer with its own memory; host-visible domains stay mapped.
struct Buffer {
  vk::Unique<VkBuffer> buffer;
  vk::Unique<VkDeviceMemory> memory;
  VkDeviceSize size = 0;
  void* mapped = nullptr;
};

struct Image {
  vk::Unique<VkImage> image;
  vk::Unique<VkDeviceMemory> memory;
  vk::Unique<VkImageView> view;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{};
};

struct BufferDesc {
  VkDeviceSize size = 0;  ///< bytes; at least 16 are allocated
  VkBufferUsageFlags usage = 0;
  MemoryDomain domain = MemoryDomain::device;
};

/// A 2-D, one-mip, one-layer image in device memory with a view of `aspect`.
struct ImageDesc {
  VkExtent2D extent{};
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  VkImageUsageFlags usage = 0;
  VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
};

struct SamplerDesc {
  VkFilter filter = VK_FILTER_LINEAR;
  VkSamplerAddressMode address = VK_SAMPLER_ADDRESS_MODE_REPEAT;
};

Buffer buffer_create(Device& device, const BufferDesc& desc);
/// A device-local buffer holding `bytes`, copied through a staging buffer (waits for the copy).
Buffer buffer_upload(Device& device, std::span<const std::byte> bytes, VkBufferUsageFlags usage);
/// Replaces `buffer` by one twice as large (or `need`) when it holds less than `need` bytes; the
/// old one goes to `garbage`, to be freed once the GPU is done with it. True when it was replaced.
bool buffer_grow(Device& device, Buffer& buffer, std::vector<Buffer>& garbage, VkDeviceSize need, VkBufferUsageFlags usage,
                 MemoryDomain domain);

Image image_create(Device& device, const ImageDesc& desc);
vk::Unique<VkImageView> image_view_create(Device& device, VkImage image, VkFormat format, VkImageAspectFlags aspect);
/// An RGBA8 sampled image holding the texture's pixels, left in SHADER_READ_ONLY_OPTIMAL.
Image texture_upload(Device& device, const assets::ModelTexture& texture);
vk::Unique<VkSampler> sampler_create(Device& device, const SamplerDesc& desc);

/// A layout transition of a colour image's first mip and layer.
void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src_access,
                   VkAccessFlags dst_access, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage);

}  // namespace engine::render
