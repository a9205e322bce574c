// check_nist_fit POINTS.csv REFERENCE.fit.json FIT.json: compares the sphere
// that `probecal fit-sphere POINTS.csv --json FIT.json` wrote with a NIST
// least-squares sphere reference (tests/data/nist-sphere/README.md), in exact
// decimal arithmetic on the numbers as both files write them. Exits 0 when
// they agree, 1 when they do not, 2 on unreadable input; prints every
// component, its difference and the tolerance either way.
//
// Tolerance: the centre and the radius (the reference diameter / 2) must agree
// within 2 epsilon * (the largest |coordinate| of the points), epsilon =
// 2^-52: 2 ulps of the data's largest coordinate, 4.1e-13 mm for sph5
// (coordinates ~930 mm), about 1e-15 mm for sph11 and sph14. That is what
// double arithmetic allows: reading the decimals into doubles moves the exact
// fit by under half such an ulp, and the fit's own rounding and printing the
// result add about one more (tests/unit/sphere_fit_geometric_test.cc,
// NistSphereTest, measures the same). A fixed-radius fit at the reference
// radius has the reference centre: the same tolerance.
//
// Numbers are held as integers in units of 1e-24 mm (__int128, at most 37
// digits: |x| < 1e13 mm), digits below 1e-24 truncated; the differences are
// exact to that. The fit must also count every point of the file.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

__extension__ using Fixed = __int128;  // units of 1e-24 mm
constexpr int kFractionDigits = 24;
// 2 epsilon = 2^-51.
constexpr Fixed kTwoEpsilonDivisor = static_cast<Fixed>(1) << 51;

struct Failure {
  std::string message;
};

bool ReadFile(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  *text = buffer.str();
  return true;
}

// Parses a decimal number, [sign] digits [. digits] [e [sign] digits], into
// units of 1e-24. Returns false if `text` is not one or is too large.
bool ToFixed(const std::string& text, Fixed* value) {
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
    negative = text[i] == '-';
    ++i;
  }
  std::string digits;
  int fraction_length = 0;
  bool in_fraction = false;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (c >= '0' && c <= '9') {
      digits += c;
      if (in_fraction) ++fraction_length;
    } else if (c == '.' && !in_fraction) {
      in_fraction = true;
    } else {
      break;
    }
  }
  if (digits.empty()) return false;
  int exponent = 0;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool exponent_negative = false;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
      exponent_negative = text[i] == '-';
      ++i;
    }
    if (i == text.size()) return false;
    for (; i < text.size(); ++i) {
      if (text[i] < '0' || text[i] > '9' || exponent > 1000) return false;
      exponent = exponent * 10 + (text[i] - '0');
    }
    if (exponent_negative) exponent = -exponent;
  }
  if (i != text.size()) return false;
  // value = digits * 10^(exponent - fraction_length), in units of 1e-24.
  const int shift = exponent - fraction_length + kFractionDigits;
  if (shift >= 0) {
    digits.append(static_cast<std::size_t>(shift), '0');
  } else if (static_cast<std::size_t>(-shift) >= digits.size()) {
    digits = "0";
  } else {
    digits.resize(digits.size() - static_cast<std::size_t>(-shift));
  }
  const std::size_t first = digits.find_first_not_of('0');
  if (first != std::string::npos && digits.size() - first > 37) return false;
  Fixed magnitude = 0;
  for (char c : digits) magnitude = magnitude * 10 + (c - '0');
  *value = negative ? -magnitude : magnitude;
  return true;
}

Fixed Abs(Fixed v) { return v < 0 ? -v : v; }

// `units` of 1e-24 mm as "d.dde-XX" (three digits, truncated).
std::string Format(Fixed units) {
  if (units == 0) return "0";
  std::string sign = units < 0 ? "-" : "";
  std::string digits;
  for (Fixed v = Abs(units); v > 0; v /= 10) {
    digits.insert(digits.begin(),
                  static_cast<char>('0' + static_cast<int>(v % 10)));
  }
  const int exponent = static_cast<int>(digits.size()) - 1 - kFractionDigits;
  std::string out = sign + digits.substr(0, 1);
  if (digits.size() > 1) out += "." + digits.substr(1, 2);
  return out + "e" + std::to_string(exponent);
}

// The text of the JSON number after position `*at`, bare or in a string,
// with *at moved past it; "" if there is none.
std::string NextNumber(const std::string& json, std::size_t* at) {
  const std::size_t start = json.find_first_of("+-0123456789\"", *at);
  if (start == std::string::npos) return "";
  if (json[start] == '"') {
    const std::size_t end = json.find('"', start + 1);
    if (end == std::string::npos) return "";
    *at = end + 1;
    return json.substr(start + 1, end - start - 1);
  }
  const std::size_t end = json.find_first_not_of("+-0123456789.eE", start);
  *at = end == std::string::npos ? json.size() : end;
  return json.substr(start, *at - start);
}

// The value of "key" in `json`: `count` numbers (an array if count > 1).
std::vector<std::string> Numbers(const std::string& json,
                                 const std::string& path,
                                 const std::string& key, int count) {
  std::size_t at = json.find("\"" + key + "\"");
  if (at == std::string::npos) {
    throw Failure{path + ": no \"" + key + "\""};
  }
  at = json.find(':', at);
  std::vector<std::string> numbers;
  for (int k = 0; k < count && at != std::string::npos; ++k) {
    numbers.push_back(NextNumber(json, &at));
  }
  if (static_cast<int>(numbers.size()) != count) {
    throw Failure{path + ": \"" + key + "\" is not " + std::to_string(count) +
                  " number(s)"};
  }
  return numbers;
}

Fixed ParseOrFail(const std::string& text, const std::string& where) {
  Fixed value = 0;
  if (!ToFixed(text, &value)) {
    throw Failure{where + ": not a decimal number below 1e13: '" + text +
                  "'"};
  }
  return value;
}

// The largest |coordinate| of the points file (header `x,y,z`, comments '#').
Fixed LargestCoordinate(const std::string& path, int* count) {
  std::string text;
  if (!ReadFile(path, &text)) throw Failure{"cannot read " + path};
  std::istringstream lines(text);
  std::string line;
  Fixed largest = 0;
  *count = 0;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#' ||
        std::string("xXyYzZ").find(line[first]) != std::string::npos) {
      continue;
    }
    std::istringstream fields(line);
    std::string field;
    int columns = 0;
    while (std::getline(fields, field, ',')) {
      const std::size_t b = field.find_first_not_of(" \t");
      const std::size_t e = field.find_last_not_of(" \t");
      field = b == std::string::npos ? "" : field.substr(b, e - b + 1);
      const Fixed v =
          ParseOrFail(field, path + ":" + std::to_string(line_number));
      if (Abs(v) > largest) largest = Abs(v);
      ++columns;
    }
    if (columns != 3) {
      throw Failure{path + ":" + std::to_string(line_number) +
                    ": expected 3 columns"};
    }
    ++*count;
  }
  if (*count == 0) throw Failure{path + ": no points"};
  return largest;
}

int Run(const std::string& csv, const std::string& reference_path,
        const std::string& fit_path) {
  int count = 0;
  const Fixed largest = LargestCoordinate(csv, &count);
  const Fixed tolerance = largest / kTwoEpsilonDivisor;

  std::string ours;
  std::string theirs;
  if (!ReadFile(fit_path, &ours)) throw Failure{"cannot read " + fit_path};
  if (!ReadFile(reference_path, &theirs)) {
    throw Failure{"cannot read " + reference_path};
  }
  const std::vector<std::string> our_center =
      Numbers(ours, fit_path, "center", 3);
  const std::string our_radius = Numbers(ours, fit_path, "radius", 1)[0];
  const std::vector<std::string> their_center =
      Numbers(theirs, reference_path, "center", 3);
  const std::string their_diameter =
      Numbers(theirs, reference_path, "diameter", 1)[0];
  const std::string our_count = Numbers(ours, fit_path, "count", 1)[0];
  if (our_count != std::to_string(count)) {
    throw Failure{fit_path + ": count " + our_count + ", but " + csv +
                  " has " + std::to_string(count) + " points"};
  }

  std::vector<std::string> failed;
  Fixed worst = 0;
  for (int k = 0; k < 3; ++k) {
    const Fixed difference =
        Abs(ParseOrFail(our_center[k], fit_path) -
            ParseOrFail(their_center[k], reference_path));
    std::printf("center[%d]  ours %s  NIST %s  |difference| %s mm\n", k,
                our_center[k].c_str(), their_center[k].c_str(),
                Format(difference).c_str());
    if (difference > tolerance) {
      failed.push_back("center[" + std::to_string(k) + "]");
    }
    if (difference > worst) worst = difference;
  }
  // |r - D / 2| <= tolerance as |2 r - D| <= 2 tolerance: exact.
  const Fixed twice_difference =
      Abs(2 * ParseOrFail(our_radius, fit_path) -
          ParseOrFail(their_diameter, reference_path));
  std::printf("radius     ours %s  NIST %s / 2  |difference| %s mm\n",
              our_radius.c_str(), their_diameter.c_str(),
              Format(twice_difference / 2).c_str());
  if (twice_difference > 2 * tolerance) failed.push_back("radius");
  if (twice_difference / 2 > worst) worst = twice_difference / 2;

  std::printf(
      "%s: %d points; largest difference %s mm, tolerance %s mm (2 eps * "
      "largest |coordinate|, %.6g mm)\n",
      csv.c_str(), count, Format(worst).c_str(), Format(tolerance).c_str(),
      static_cast<double>(largest) * 1e-24);
  if (!failed.empty()) {
    std::string names;
    for (const std::string& name : failed) {
      names += (names.empty() ? "" : ", ") + name;
    }
    std::printf("FAILED: %s not within the tolerance of the NIST reference "
                "%s\n",
                names.c_str(), reference_path.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr,
                 "usage: check_nist_fit POINTS.csv REFERENCE.fit.json "
                 "FIT.json\n");
    return 2;
  }
  try {
    return Run(argv[1], argv[2], argv[3]);
  } catch (const Failure& failure) {
    std::printf("FAILED: %s\n", failure.message.c_str());
    return 2;
  }
}
