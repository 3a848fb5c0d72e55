"""Just enough of the PE and Mach-O formats to check how a native module links, with no tool of the
target platform: the DLLs a Windows module imports; a Mach-O module's load commands, how its
undefined symbols bind, and its code signature."""
import struct
from dataclasses import dataclass, field


def pe_imports(data):
    """The DLL names in a PE image's import directory (and its delay-load directory), in order."""
    (pe_offset,) = struct.unpack_from("<I", data, 0x3C)
    if data[pe_offset:pe_offset + 4] != b"PE\0\0":
        raise ValueError("not a PE image")
    machine, sections, _, _, _, optional_size, _ = struct.unpack_from("<HHIIIHH", data, pe_offset + 4)
    optional = pe_offset + 24
    magic = struct.unpack_from("<H", data, optional)[0]
    if magic != 0x20B:
        raise ValueError("not a PE32+ (64-bit) image")
    directories = optional + 112
    section_table = optional + optional_size
    table = [struct.unpack_from("<8sIIII", data, section_table + 40 * i) for i in range(sections)]

    def file_offset(rva):
        for _, virtual_size, address, raw_size, raw_offset in table:
            if address <= rva < address + max(virtual_size, raw_size):
                return raw_offset + rva - address
        raise ValueError(f"RVA {rva:#x} is in no section")

    def c_string(offset):
        return data[offset:data.index(b"\0", offset)].decode("ascii")

    names = []
    for index, entry_size, name_field in ((1, 20, 12), (13, 32, 4)):  # imports, delay-load imports
        rva, size = struct.unpack_from("<II", data, directories + 8 * index)
        if rva == 0:
            continue
        offset = file_offset(rva)
        while True:
            entry = data[offset:offset + entry_size]
            if entry == b"\0" * entry_size:
                break
            (name_rva,) = struct.unpack_from("<I", entry, name_field)
            names.append(c_string(file_offset(name_rva)))
            offset += entry_size
    return names


MH_MAGIC_64 = 0xFEEDFACF
LC_LOAD_DYLIB, LC_LOAD_WEAK_DYLIB, LC_REEXPORT_DYLIB, LC_LAZY_LOAD_DYLIB = 0xC, 0x80000018, 0x8000001F, 0x20
LC_ID_DYLIB = 0xD
LC_RPATH, LC_SYMTAB, LC_CODE_SIGNATURE = 0x8000001C, 0x2, 0x1D
LC_DYLD_INFO, LC_DYLD_INFO_ONLY, LC_DYLD_CHAINED_FIXUPS = 0x22, 0x80000022, 0x80000034
FLAT_LOOKUP = -2  # a bind's special library ordinal: the symbol is looked up in the process at load time
CS_ADHOC = 0x2


@dataclass
class MachO:
    cpu: str                                   # "x86_64" or "arm64"
    file_type: int                             # 6 MH_DYLIB, 8 MH_BUNDLE
    dylibs: list = field(default_factory=list)  # install names of the libraries it loads
    install_name: str | None = None             # its own, when it is a dylib
    rpaths: list = field(default_factory=list)
    undefined: set = field(default_factory=set)  # undefined external symbols (the symbol table)
    binds: dict = field(default_factory=dict)      # bound symbol -> library ordinal (FLAT_LOOKUP, or 1..n
                                                   # for the n-th loaded library, 0 the image itself)
    signature_flags: int | None = None          # the code directory's flags, None when unsigned


def macho(data):
    magic, cpu_type, _, file_type, commands, _, _, _ = struct.unpack_from("<IiiIIIII", data, 0)
    if magic != MH_MAGIC_64:
        raise ValueError("not a 64-bit little-endian Mach-O file")
    cpu = {0x01000007: "x86_64", 0x0100000C: "arm64"}.get(cpu_type, hex(cpu_type))
    result = MachO(cpu=cpu, file_type=file_type)
    offset = 32
    for _ in range(commands):
        command, size = struct.unpack_from("<II", data, offset)
        if command in (LC_LOAD_DYLIB, LC_LOAD_WEAK_DYLIB, LC_REEXPORT_DYLIB, LC_LAZY_LOAD_DYLIB, LC_RPATH, LC_ID_DYLIB):
            (name_offset,) = struct.unpack_from("<I", data, offset + 8)
            raw = data[offset + name_offset:offset + size]
            name = raw[:raw.index(b"\0")].decode()
            if command == LC_ID_DYLIB:
                result.install_name = name
            else:
                (result.rpaths if command == LC_RPATH else result.dylibs).append(name)
        elif command == LC_SYMTAB:
            symbols, count, strings, _ = struct.unpack_from("<IIII", data, offset + 8)
            for i in range(count):
                name_index, kind, _, _, _ = struct.unpack_from("<IBBhQ", data, symbols + 16 * i)
                if kind & 0x0E == 0 and kind & 0x01:  # N_UNDF and N_EXT
                    result.undefined.add(data[strings + name_index:data.index(b"\0", strings + name_index)].decode())
        elif command in (LC_DYLD_INFO, LC_DYLD_INFO_ONLY):
            _, _, bind, bind_size, _, _, lazy, lazy_size = struct.unpack_from("<8I", data, offset + 8)[:8]
            for start, length in ((bind, bind_size), (lazy, lazy_size)):
                result.binds.update(_bind_opcodes(data[start:start + length]))
        elif command == LC_DYLD_CHAINED_FIXUPS:
            start, _ = struct.unpack_from("<II", data, offset + 8)
            result.binds.update(_chained_imports(data, start))
        elif command == LC_CODE_SIGNATURE:
            blob, _ = struct.unpack_from("<II", data, offset + 8)
            result.signature_flags = _code_directory_flags(data, blob)
        offset += size
    return result


def _uleb(data, i):
    value = shift = 0
    while True:
        byte = data[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, i


def _bind_opcodes(stream):
    """{symbol: library ordinal} of a dyld bind (or lazy bind) opcode stream."""
    binds, ordinal, symbol, i = {}, 0, None, 0
    while i < len(stream):
        opcode, immediate = stream[i] & 0xF0, stream[i] & 0x0F
        i += 1
        if opcode == 0x10:  # SET_DYLIB_ORDINAL_IMM
            ordinal = immediate
        elif opcode == 0x20:  # SET_DYLIB_ORDINAL_ULEB
            ordinal, i = _uleb(stream, i)
        elif opcode == 0x30:  # SET_DYLIB_SPECIAL_IMM: 0, -1, -2 as a sign-extended nibble
            ordinal = immediate - 16 if immediate else 0
        elif opcode == 0x40:  # SET_SYMBOL_TRAILING_FLAGS_IMM, then the name
            end = stream.index(b"\0", i)
            symbol, i = stream[i:end].decode(), end + 1
        elif opcode in (0x60, 0x70, 0x80, 0xA0):  # addend, segment and offset, add address: one number
            _, i = _uleb(stream, i)
            if opcode == 0xA0:
                binds[symbol] = ordinal
        elif opcode == 0xC0:  # DO_BIND_ULEB_TIMES_SKIPPING_ULEB
            _, i = _uleb(stream, i)
            _, i = _uleb(stream, i)
            binds[symbol] = ordinal
        elif opcode in (0x90, 0xB0):  # DO_BIND, DO_BIND_ADD_ADDR_IMM_SCALED
            binds[symbol] = ordinal
        elif opcode == 0xD0:  # THREADED: sub-opcodes without operands but one ULEB for the table size
            if immediate == 0:
                _, i = _uleb(stream, i)
            else:
                binds[symbol] = ordinal
    return binds


def _chained_imports(data, start):
    """{symbol: library ordinal} of an LC_DYLD_CHAINED_FIXUPS payload's import table."""
    _, _, imports_offset, symbols_offset, count, import_format, _ = struct.unpack_from("<7I", data, start)
    binds = {}
    for k in range(count):
        if import_format in (1, 2):  # lib_ordinal:8 weak:1 name_offset:23 (format 2 adds an addend)
            (raw,) = struct.unpack_from("<I", data, start + imports_offset + (4 if import_format == 1 else 8) * k)
            ordinal, name_offset = raw & 0xFF, raw >> 9
            ordinal = ordinal - 256 if ordinal >= 0xF0 else ordinal
        else:  # format 3: lib_ordinal:16 weak:1 reserved:15 name_offset:32, then a 64-bit addend
            (raw,) = struct.unpack_from("<Q", data, start + imports_offset + 16 * k)
            ordinal, name_offset = raw & 0xFFFF, raw >> 32
            ordinal = ordinal - 65536 if ordinal >= 0xFFF0 else ordinal
        name_start = start + symbols_offset + name_offset
        binds[data[name_start:data.index(b"\0", name_start)].decode()] = ordinal
    return binds


def _code_directory_flags(data, blob):
    """The flags of the first code directory in the signature super-blob at `blob` (big-endian)."""
    magic, _, count = struct.unpack_from(">III", data, blob)
    if magic != 0xFADE0CC0:
        raise ValueError("the code signature is not an embedded signature super-blob")
    for i in range(count):
        _, index_offset = struct.unpack_from(">II", data, blob + 12 + 8 * i)
        directory = blob + index_offset
        if struct.unpack_from(">I", data, directory)[0] == 0xFADE0C02:
            return struct.unpack_from(">I", data, directory + 12)[0]
    raise ValueError("the code signature has no code directory")
