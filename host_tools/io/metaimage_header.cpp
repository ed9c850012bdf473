// SPDX-License-Identifier: Apache-2.0
// Parsing and checking of MetaImage headers (see metaimage_header.hpp).
#include "io/metaimage_header.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <map>
#include <string_view>
#include <vector>

#include "io/direction.hpp"
#include "io/file_error.hpp"

namespace drr::io::detail {
namespace {

// A header is a few hundred bytes. The limits only stop us from reading a large binary file that
// is not a MetaImage into memory one "line" at a time.
constexpr std::size_t max_line_chars = 64 * 1024;
constexpr std::size_t max_header_chars = 1024 * 1024;

// The direction's columns must be orthonormal to this tolerance: writers print them from floats
// (ITK with 6 to 17 digits), so an exact test would refuse matrices that only differ by rounding.
constexpr double direction_tolerance = 1e-4;

constexpr std::string_view whitespace = " \t\r\n\v\f";

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(whitespace);
    if (first == std::string_view::npos) return {};
    const auto last = s.find_last_not_of(whitespace);
    return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (true) {
        i = s.find_first_not_of(whitespace, i);
        if (i == std::string_view::npos) break;
        std::size_t j = s.find_first_of(whitespace, i);
        if (j == std::string_view::npos) j = s.size();
        out.push_back(s.substr(i, j - i));
        i = j;
    }
    return out;
}

// from_chars rather than strtod/stoi: it ignores the C locale (a host tool that called setlocale
// would otherwise read "0,5" rules) and tells us whether the whole token was a number.
bool parse_int(std::string_view t, long long &out) {
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
    return r.ec == std::errc() && r.ptr == t.data() + t.size() && !t.empty();
}

// Shortest text that reads back as x (for error messages).
std::string to_text(double x) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

enum class Number { ok, not_a_number, out_of_range };

// out_of_range: a number whose magnitude a double cannot hold (1e999, or 1e-999 underflowing).
Number parse_double(std::string_view t, double &out) {
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
    if (t.empty() || r.ptr != t.data() + t.size()) return Number::not_a_number;
    if (r.ec == std::errc::result_out_of_range) return Number::out_of_range;
    return r.ec == std::errc() ? Number::ok : Number::not_a_number;
}

// The header as read: key -> value, both trimmed. Keys are case-sensitive, as in MetaIO.
class Fields {
public:
    explicit Fields(const std::string &path) : path_(path) {}

    [[noreturn]] void fail(const std::string &problem) const { throw FileError(path_, problem); }

    void add(std::string key, std::string value) {
        if (values_.count(key)) fail(printable(key) + " given twice");
        values_.emplace(std::move(key), std::move(value));
    }

    const std::string *find(const std::string &key) const {
        const auto it = values_.find(key);
        return it == values_.end() ? nullptr : &it->second;
    }

    const std::string &require(const std::string &key) const {
        const std::string *v = find(key);
        if (!v) fail("missing " + key);
        return *v;
    }

    long long integer(const std::string &key, const std::string &value) const {
        long long x = 0;
        if (!parse_int(trim(value), x)) fail(key + " value '" + printable(value) + "' is not an integer");
        return x;
    }

    // MetaIO reads a boolean from its first letter (True/true/T/1 or False/false/F/0); so do we,
    // but anything else is an error rather than silently false.
    bool boolean(const std::string &key, const std::string &value) const {
        const std::string_view v = trim(value);
        if (v == "True" || v == "true" || v == "TRUE" || v == "T" || v == "1") return true;
        if (v == "False" || v == "false" || v == "FALSE" || v == "F" || v == "0") return false;
        fail(key + " value '" + printable(value) + "' is not True or False");
    }

    template <std::size_t N>
    std::array<double, N> doubles(const std::string &key, const std::string &value) const {
        const auto tokens = split(value);
        if (tokens.size() != N)
            fail(key + " has " + std::to_string(tokens.size()) + " values, expected " + std::to_string(N));
        std::array<double, N> out{};
        for (std::size_t i = 0; i < N; ++i) {
            const Number n = parse_double(tokens[i], out[i]);
            if (n == Number::out_of_range)
                fail(key + " value '" + printable(tokens[i]) + "' is out of range of a double");
            if (n != Number::ok) fail(key + " value '" + printable(tokens[i]) + "' is not a number");
            if (!std::isfinite(out[i])) fail(key + " value '" + printable(tokens[i]) + "' is not finite");
        }
        return out;
    }

private:
    const std::string &path_;
    std::map<std::string, std::string> values_;
};

// Reads one line into `line` (without its '\n'; a trailing '\r' is trimmed later). Returns false at
// end of file with nothing read; sets `ended` when the line is the file's last and has no '\n'.
// `total` counts header bytes so far.
bool read_line(std::istream &in, std::string &line, bool &ended, std::size_t &total, const Fields &f) {
    line.clear();
    ended = false;
    char c = 0;
    bool any = false;
    while (in.get(c)) {
        any = true;
        if (++total > max_header_chars)
            f.fail("no ElementDataFile in the first 1 MiB (is this a MetaImage file?)");
        if (c == '\n') return true;
        if (line.size() >= max_line_chars) f.fail("header line too long (is this a MetaImage file?)");
        line.push_back(c);
    }
    ended = true;
    return any;
}

// The direction of `key`, when given: MetaIO writes one axis per three numbers (ITK's
// MetaImageIO reads numbers 3a..3a+2 as the direction of axis a), so they are the matrix's columns.
std::optional<ct::Matrix3> read_direction(const Fields &f, const std::string &key) {
    const std::string *v = f.find(key);
    if (!v) return std::nullopt;
    const auto axes = f.doubles<9>(key, *v);
    ct::Matrix3 m{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[std::size_t(3 * r + c)] = axes[std::size_t(3 * c + r)];
    ct::Matrix3 exact{};
    if (!orthonormalise(m, direction_tolerance, &exact))
        f.fail(key + " = " + printable(*v) + ": the voxel axes are not unit and orthogonal");
    return exact;
}

}  // namespace

std::string printable(std::string_view text, std::size_t max_chars) {
    std::string shown(text.substr(0, max_chars));
    for (char &ch : shown)
        if (static_cast<unsigned char>(ch) < 32 || static_cast<unsigned char>(ch) > 126) ch = '?';
    if (text.size() > max_chars) shown += "...";
    return shown;
}

std::size_t voxel_bytes(ct::VoxelKind kind) { return kind == ct::VoxelKind::i16 ? 2 : 4; }

const char *element_type_name(ct::VoxelKind kind) { return kind == ct::VoxelKind::i16 ? "MET_SHORT" : "MET_FLOAT"; }

MetaHeader read_metaimage_header(std::istream &in, const std::string &path) {
    Fields f(path);

    // 1. Collect "Key = Value" lines up to ElementDataFile, which MetaIO requires to be the last
    //    key: whatever follows it is data (LOCAL) or, for a separate data file, not header.
    std::string line;
    std::size_t total = 0;
    int line_no = 0;
    bool have_data_file = false;
    bool ended = false;
    bool data_file_unterminated = false;
    while (read_line(in, line, ended, total, f)) {
        ++line_no;
        const std::string_view text = trim(line);
        if (text.empty()) continue;
        const auto eq = text.find('=');
        const std::string_view key = eq == std::string_view::npos ? std::string_view{} : trim(text.substr(0, eq));
        // Only ElementDataFile may end without a '\n' (a .mhd written without a final newline);
        // any other unterminated line means the file was cut off inside the header.
        if (ended && key != "ElementDataFile")
            f.fail("truncated header: the file ends inside line " + std::to_string(line_no) +
                   ", before ElementDataFile");
        if (key.empty()) {
            f.fail("malformed header line " + std::to_string(line_no) + " '" + printable(text, 40) +
                   "' (expected Key = Value; is this a MetaImage file?)");
        }
        f.add(std::string(key), std::string(trim(text.substr(eq + 1))));
        if (key == "ElementDataFile") {
            have_data_file = true;
            data_file_unterminated = ended;
            break;
        }
    }
    if (!have_data_file) f.fail("missing ElementDataFile (the header ends without it)");

    MetaHeader h;

    // 2. What kind of object and voxels. Optional keys that MetaIO defaults are checked when given.
    if (const std::string *v = f.find("ObjectType"); v && *v != "Image")
        f.fail("ObjectType " + printable(*v) + " not supported (only Image)");
    const long long ndims = f.integer("NDims", f.require("NDims"));
    if (ndims != 3) f.fail("NDims = " + std::to_string(ndims) + " not supported (only 3)");
    if (const std::string *v = f.find("ElementNumberOfChannels")) {
        const long long ch = f.integer("ElementNumberOfChannels", *v);
        if (ch != 1) f.fail("ElementNumberOfChannels = " + std::to_string(ch) + " not supported (only 1)");
    }
    const std::string &type = f.require("ElementType");
    if (type == "MET_SHORT")
        h.kind = ct::VoxelKind::i16;
    else if (type == "MET_FLOAT")
        h.kind = ct::VoxelKind::f32;
    else
        f.fail("ElementType " + printable(type) + " not supported (only MET_SHORT and MET_FLOAT)");

    // 3. How the voxels are stored.
    if (const std::string *v = f.find("BinaryData"); v && !f.boolean("BinaryData", *v))
        f.fail("BinaryData = False (voxels as text) not supported");
    for (const char *key : {"BinaryDataByteOrderMSB", "ElementByteOrderMSB"})
        if (const std::string *v = f.find(key); v && f.boolean(key, *v))
            f.fail(std::string(key) + " = True (big-endian data) not supported");
    if (const std::string *v = f.find("CompressedData")) h.compressed = f.boolean("CompressedData", *v);
    // Checked whenever given, as the other optional keys are; it only counts for compressed data.
    if (const std::string *v = f.find("CompressedDataSize")) {
        const long long n = f.integer("CompressedDataSize", *v);
        if (n <= 0) f.fail("CompressedDataSize = " + std::to_string(n) + " must be positive");
        if (h.compressed) h.compressed_bytes = static_cast<std::uint64_t>(n);
    }
    if (const std::string *v = f.find("HeaderSize")) {
        // HeaderSize skips bytes at the start of the data file; -1 means "the data are the last
        // bytes of the file". Neither occurs in what ITK or Plastimatch write, so only 0 is taken.
        const long long n = f.integer("HeaderSize", *v);
        if (n == -1) f.fail("HeaderSize = -1 (data at the end of the file) not supported");
        if (n != 0) f.fail("HeaderSize = " + std::to_string(n) + " not supported (only 0)");
    }

    // 4. Geometry.
    {
        const std::string &v = f.require("DimSize");
        const auto tokens = split(v);
        if (tokens.size() != 3) f.fail("DimSize has " + std::to_string(tokens.size()) + " values, expected 3");
        std::size_t count = 1;
        for (int a = 0; a < 3; ++a) {
            long long d = 0;
            if (!parse_int(tokens[std::size_t(a)], d))
                f.fail("DimSize value '" + printable(tokens[std::size_t(a)]) + "' is not an integer");
            if (d <= 0) f.fail("DimSize value " + std::to_string(d) + " is not positive");
            if (d > INT_MAX) f.fail("DimSize value " + std::to_string(d) + " is too large");
            h.dims[std::size_t(a)] = int(d);
            if (count > SIZE_MAX / std::size_t(d)) f.fail("DimSize " + printable(v) + ": voxel count overflows");
            count *= std::size_t(d);
        }
        // A std::vector holds at most PTRDIFF_MAX bytes.
        if (count > std::size_t(PTRDIFF_MAX) / voxel_bytes(h.kind))
            f.fail("DimSize " + printable(v) + ": data size overflows");
        h.voxel_count = count;
        h.data_bytes = count * voxel_bytes(h.kind);
    }
    {
        // MetaIO falls back on ElementSize (the voxel's extent) when ElementSpacing (the distance
        // between voxel centres) is absent; for a CT the two are the same.
        const char *key = f.find("ElementSpacing") ? "ElementSpacing" : "ElementSize";
        if (!f.find(key)) f.fail("missing ElementSpacing (and no ElementSize)");
        h.spacing_mm = f.doubles<3>(key, *f.find(key));
        for (double s : h.spacing_mm)
            if (!(s > 0)) f.fail(std::string(key) + " value " + to_text(s) + " is not positive");
    }
    {
        // Offset, Origin and Position are synonyms in MetaIO. When more than one is given they must
        // agree, or we would be guessing which one the writer meant.
        const char *first = nullptr;
        for (const char *key : {"Offset", "Origin", "Position"}) {
            const std::string *v = f.find(key);
            if (!v) continue;
            const auto o = f.doubles<3>(key, *v);
            if (first && o != h.origin_mm) f.fail(std::string(first) + " and " + key + " disagree");
            if (!first) h.origin_mm = o;
            first = key;
        }
    }
    {
        // TransformMatrix, Rotation and Orientation are synonyms too, and must agree when repeated.
        // CenterOfRotation does not move the voxels (ITK ignores it when it reads an image), and
        // AnatomicalOrientation is a label that ITK itself ignores when it builds the image
        // direction, so both are ignored.
        const char *first = nullptr;
        for (const char *key : {"TransformMatrix", "Rotation", "Orientation"}) {
            const std::optional<ct::Matrix3> d = read_direction(f, key);
            if (!d) continue;
            if (first) {
                for (std::size_t e = 0; e < 9; ++e)
                    if (std::fabs((*d)[e] - h.direction[e]) > direction_tolerance)
                        f.fail(std::string(first) + " and " + key + " disagree");
            } else {
                h.direction = *d;
                first = key;
            }
        }
    }

    // 5. Where the voxels are.
    const std::string &df = f.require("ElementDataFile");
    if (df == "LOCAL" || df == "Local" || df == "local") {
        h.local = true;
    } else if (df.empty()) {
        f.fail("ElementDataFile is empty");
    } else if (df.rfind("LIST", 0) == 0) {
        f.fail("ElementDataFile = LIST (one file per slice) not supported");
    } else if (df.find('%') != std::string::npos && split(df).size() > 1) {
        f.fail("ElementDataFile = " + printable(df) + " (a file-name pattern) not supported");
    } else {
        h.data_file = df;
        h.data_file_unterminated = data_file_unterminated;
    }
    return h;
}

}  // namespace drr::io::detail
