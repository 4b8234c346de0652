#include "resources.hpp"

#include <algorithm>
#include <cstring>

namespace engine::render {

namespace {

std::uint32_t memory_type(const Device& device, std::uint32_t bits, MemoryDomain domain) {
  const auto& memory = device.memory_properties();
  auto pick = [&](VkMemoryPropertyFlags want) -> int {
    for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i)
      if ((bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & want) == want) return int(i);
    return -1;
  };
  int t = -1;
  switch (domain) {
    case MemoryDomain::device: t = pick(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT); break;
    case MemoryDomain::upload: t = pick(VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT); break;
    case MemoryDomain::readback:
      t = pick(VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
      if (t < 0) t = pick(VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      break;
  }
  if (t < 0) t = pick(0);
  if (t < 0) throw core::FatalError("no Vulkan memory type for a resource");
  return std::uint32_t(t);
}

vk::Unique<VkDeviceMemory> memory_allocate(Device& device, const VkMemoryRequirements& req, MemoryDomain domain) {
  auto ai = vk::make<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = memory_type(device, req.memoryTypeBits, domain);
  VkDeviceMemory mem;
  ENGINE_VK_CHECK(vkAllocateMemory(device, &ai, nullptr, &mem));
  return vk::own(device.get(), mem, vkFreeMemory);
}

}  // namespace

Buffer buffer_create(Device& device, const BufferDesc& desc) {
  Buffer b;
  auto bi = vk::make<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  bi.size = std::max<VkDeviceSize>(desc.size, 16);
  bi.usage = desc.usage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buf;
  ENGINE_VK_CHECK(vkCreateBuffer(device, &bi, nullptr, &buf));
  b.buffer = vk::own(device.get(), buf, vkDestroyBuffer);
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, buf, &req);
  b.memory = memory_allocate(device, req, desc.domain);
  ENGINE_VK_CHECK(vkBindBufferMemory(device, buf, b.memory, 0));
  b.size = bi.size;
  if (desc.domain != MemoryDomain::device) ENGINE_VK_CHECK(vkMapMemory(device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  return b;
}

Buffer buffer_upload(Device& device, std::span<const std::byte> bytes, VkBufferUsageFlags usage) {
  const VkDeviceSize size = bytes.size();
  Buffer staging = buffer_create(device, {size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryDomain::upload});
  if (size) std::memcpy(staging.mapped, bytes.data(), size);
  Buffer b = buffer_create(device, {size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryDomain::device});
  device.one_shot([&](VkCommandBuffer cmd) {
    VkBufferCopy c{0, 0, size};
    vkCmdCopyBuffer(cmd, staging.buffer, b.buffer, 1, &c);
  });
  return b;
}

bool buffer_grow(Device& device, Buffer& buffer, std::vector<Buffer>& garbage, VkDeviceSize need, VkBufferUsageFlags usage,
                 MemoryDomain domain) {
  if (buffer.size >= need) return false;
  garbage.push_back(std::move(buffer));
  buffer = buffer_create(device, {std::max(need, garbage.back().size * 2), usage, domain});
  return true;
}

vk::Unique<VkImageView> image_view_create(Device& device, VkImage image, VkFormat format, VkImageAspectFlags aspect) {
  auto vi = vk::make<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
  vi.image = image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {aspect, 0, 1, 0, 1};
  VkImageView view;
  ENGINE_VK_CHECK(vkCreateImageView(device, &vi, nullptr, &view));
  return vk::own(device.get(), view, vkDestroyImageView);
}

Image image_create(Device& device, const ImageDesc& desc) {
  Image im;
  auto ii = vk::make<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
  ii.imageType = VK_IMAGE_TYPE_2D;
  ii.format = desc.format;
  ii.extent = {desc.extent.width, desc.extent.height, 1};
  ii.mipLevels = 1;
  ii.arrayLayers = 1;
  ii.samples = VK_SAMPLE_COUNT_1_BIT;
  ii.tiling = VK_IMAGE_TILING_OPTIMAL;
  ii.usage = desc.usage;
  ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage img;
  ENGINE_VK_CHECK(vkCreateImage(device, &ii, nullptr, &img));
  im.image = vk::own(device.get(), img, vkDestroyImage);
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device, img, &req);
  im.memory = memory_allocate(device, req, MemoryDomain::device);
  ENGINE_VK_CHECK(vkBindImageMemory(device, img, im.memory, 0));
  im.view = image_view_create(device, img, desc.format, desc.aspect);
  im.format = desc.format;
  im.extent = desc.extent;
  return im;
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src_access,
                   VkAccessFlags dst_access, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage) {
  auto b = vk::make<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
  b.oldLayout = from;
  b.newLayout = to;
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

Image texture_upload(Device& device, const assets::ModelTexture& t) {
  VkExtent2D ext{std::uint32_t(t.width), std::uint32_t(t.height)};
  Image im = image_create(device, {ext, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                   VK_IMAGE_ASPECT_COLOR_BIT});
  Buffer staging = buffer_create(device, {t.rgba.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryDomain::upload});
  std::memcpy(staging.mapped, t.rgba.data(), t.rgba.size());
  device.one_shot([&](VkCommandBuffer cmd) {
    image_barrier(cmd, im.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy c{};
    c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    c.imageExtent = {ext.width, ext.height, 1};
    vkCmdCopyBufferToImage(cmd, staging.buffer, im.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &c);
    image_barrier(cmd, im.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
  });
  return im;
}

vk::Unique<VkSampler> sampler_create(Device& device, const SamplerDesc& desc) {
  auto si = vk::make<VkSamplerCreateInfo>(VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO);
  si.magFilter = si.minFilter = desc.filter;
  si.addressModeU = si.addressModeV = si.addressModeW = desc.address;
  si.maxLod = 0.0f;
  VkSampler s;
  ENGINE_VK_CHECK(vkCreateSampler(device, &si, nullptr, &s));
  return vk::own(device.get(), s, vkDestroySampler);
}

}  // namespace engine::render
