#include "arcpilot/tools/elf_image.hpp"

#include <array>

#include "arcpilot/fw/byte_order.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/files.hpp"

namespace arcpilot::tools {
namespace {

constexpr std::uint32_t kShtSymtab = 2;
constexpr std::uint32_t kPtLoad = 1;
constexpr std::uint16_t kEmArm = 40;

struct Reader {
  std::span<const std::uint8_t> b;
  bool ok(std::uint64_t off, std::uint64_t n) const { return off <= b.size() && n <= b.size() - off; }
  std::uint32_t u32(std::uint64_t off) const { return fw::get_u32(b, static_cast<std::size_t>(off)); }
  std::uint16_t u16(std::uint64_t off) const { return fw::get_u16(b, static_cast<std::size_t>(off)); }
  // NUL-terminated string inside [table, table + size); empty if malformed.
  std::string str(std::uint32_t table, std::uint32_t size, std::uint32_t idx) const {
    std::string s;
    for (std::uint64_t i = std::uint64_t{table} + idx; i < std::uint64_t{table} + size && i < b.size(); ++i) {
      if (b[i] == 0) return s;
      s.push_back(static_cast<char>(b[i]));
    }
    return {};
  }
};

struct Segment {
  std::uint32_t vaddr, paddr, memsz;
};

}  // namespace

// Larger files are not a firmware image (one is well under 1 MiB with its symbols).
constexpr std::size_t kMaxImageBytes = std::size_t{64} << 20;

ElfImage ElfImage::load(const std::filesystem::path& path) {
  ElfImage image;
  image.read(path);
  return image;
}

void ElfImage::read(const std::filesystem::path& path) {
  bytes_ = tools::read_input_file(path, "ELF image", kMaxImageBytes);
  const Reader r{bytes_};
  const auto fail = [&path](const std::string& what) { throw Error(path.string() + ": " + what); };
  if (!r.ok(0, 52) || bytes_[0] != 0x7F || bytes_[1] != 'E' || bytes_[2] != 'L' || bytes_[3] != 'F')
    fail("not an ELF file");
  if (bytes_[4] != 1 || bytes_[5] != 1) fail("not a 32-bit little-endian ELF");
  if (r.u16(18) != kEmArm) fail("not an ARM ELF (e_machine " + std::to_string(r.u16(18)) + ")");
  const std::uint32_t phoff = r.u32(28), shoff = r.u32(32);
  const std::uint16_t phentsize = r.u16(42), phnum = r.u16(44);
  const std::uint16_t shentsize = r.u16(46), shnum = r.u16(48), shstrndx = r.u16(50);
  if (shentsize != 40 || !r.ok(shoff, std::uint64_t{shnum} * 40) || shstrndx >= shnum)
    fail("section header table out of bounds");
  if (phnum > 0 && (phentsize != 32 || !r.ok(phoff, std::uint64_t{phnum} * 32)))
    fail("program header table out of bounds");

  std::vector<Segment> segments;
  for (std::uint16_t i = 0; i < phnum; ++i) {
    const std::uint64_t p = phoff + std::uint64_t{i} * 32;
    if (r.u32(p) == kPtLoad) segments.push_back({r.u32(p + 8), r.u32(p + 12), r.u32(p + 20)});
  }

  const std::uint64_t strhdr = shoff + std::uint64_t{shstrndx} * 40;
  const std::uint32_t stroff = r.u32(strhdr + 16), strsize = r.u32(strhdr + 20);
  if (!r.ok(stroff, strsize)) fail("section name table out of bounds");
  std::uint32_t symtab_index = 0;
  for (std::uint16_t i = 0; i < shnum; ++i) {
    const std::uint64_t h = shoff + std::uint64_t{i} * 40;
    ElfSection s;
    s.name = r.str(stroff, strsize, r.u32(h));
    s.type = r.u32(h + 4);
    s.flags = r.u32(h + 8);
    s.addr = r.u32(h + 12);
    s.offset = r.u32(h + 16);
    s.size = r.u32(h + 20);
    s.load_addr = s.addr;
    if (s.type != kShtNobits && s.size > 0 && !r.ok(s.offset, s.size))
      fail("section " + s.name + " runs past the end of the file");
    for (const auto& seg : segments) {
      if (s.addr >= seg.vaddr && std::uint64_t{s.addr} + s.size <= std::uint64_t{seg.vaddr} + seg.memsz &&
          (s.flags & kShfAlloc) != 0) {
        s.load_addr = seg.paddr + (s.addr - seg.vaddr);
        break;
      }
    }
    if (s.type == kShtSymtab) symtab_index = i;
    sections_.push_back(std::move(s));
  }
  if (symtab_index != 0) {
    const auto& st = sections_[symtab_index];
    const std::uint64_t link_hdr = shoff + std::uint64_t{symtab_index} * 40 + 24;
    const std::uint32_t link = r.u32(link_hdr);
    if (link >= shnum) fail("symbol table has no string table");
    const auto& names = sections_[link];
    for (std::uint64_t off = st.offset; off + 16 <= std::uint64_t{st.offset} + st.size; off += 16) {
      ElfSymbol sym;
      sym.name = r.str(names.offset, names.size, r.u32(off));
      sym.value = r.u32(off + 4);
      sym.size = r.u32(off + 8);
      sym.type = static_cast<std::uint8_t>(bytes_[off + 12] & 0xF);
      sym.defined = r.u16(off + 14) != 0;
      if (!sym.name.empty()) symbols_.push_back(std::move(sym));
    }
  }
}

const ElfSection* ElfImage::section(std::string_view name) const {
  for (const auto& s : sections_)
    if (s.name == name) return &s;
  return nullptr;
}

std::optional<std::uint32_t> ElfImage::symbol_value(std::string_view name) const {
  for (const auto& s : symbols_)
    if (s.defined && s.name == name) return s.value;
  return std::nullopt;
}

bool ElfImage::has_defined_symbol(std::string_view name) const { return symbol_value(name).has_value(); }

std::span<const std::uint8_t> ElfImage::section_bytes(std::string_view name) const {
  const auto* s = section(name);
  if (s == nullptr || s->type == kShtNobits) return {};
  return std::span<const std::uint8_t>(bytes_).subspan(s->offset, s->size);
}

}  // namespace arcpilot::tools
