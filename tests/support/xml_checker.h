// A minimal XML 1.0 checker for the tests of SVG output, and queries on the
// elements it returns.
//
// Enough of the grammar to prove a document well-formed: one root element,
// balanced and properly nested tags, names of the allowed characters,
// attributes quoted and not repeated, no raw '<' in attribute values, every
// '&' one of the five predefined entities or a character reference, valid
// UTF-8, and nothing but comments, processing instructions and white space
// outside the root. No DTDs or CDATA (the report uses neither).
#ifndef PROBECAL_TESTS_SUPPORT_XML_CHECKER_H_
#define PROBECAL_TESTS_SUPPORT_XML_CHECKER_H_

#include <gtest/gtest.h>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace probecal::test {

// An element as the checker found it.
struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  // character data directly inside, entities decoded
  int parent = -1;   // index in the element list
};

inline bool IsNameStart(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' ||
         c == ':';
}
inline bool IsNameChar(char c) {
  return IsNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}
inline bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

inline bool ValidUtf8(const std::string& s, std::size_t* bad) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int extra = c < 0x80           ? 0
                      : (c >> 5) == 0x6  ? 1
                      : (c >> 4) == 0xE  ? 2
                      : (c >> 3) == 0x1E ? 3
                                         : -1;
    if (extra < 0 || i + static_cast<std::size_t>(extra) >= s.size() + 1 ||
        (extra > 0 && i + static_cast<std::size_t>(extra) >= s.size())) {
      *bad = i;
      return false;
    }
    for (int k = 1; k <= extra; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) {
        *bad = i;
        return false;
      }
    }
    if (extra == 0 && c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
      *bad = i;  // control characters are not XML characters
      return false;
    }
    i += extra + 1;
  }
  return true;
}

// XmlChecker(doc).Check(&elements): "" if `doc` is well-formed (its elements
// appended in document order), else what is wrong and where.
class XmlChecker {
 public:
  explicit XmlChecker(const std::string& doc) : doc_(doc) {}

  // "" if well-formed, else what is wrong and where.
  std::string Check(std::vector<Element>* elements) {
    std::size_t bad = 0;
    if (!ValidUtf8(doc_, &bad)) return At(bad, "invalid UTF-8 or control");
    std::vector<int> open;
    int roots = 0;
    while (pos_ < doc_.size()) {
      if (doc_[pos_] != '<') {
        const std::size_t next = doc_.find('<', pos_);
        const std::size_t end = next == std::string::npos ? doc_.size() : next;
        std::string text;
        std::string error = Decode(pos_, end, &text);
        if (!error.empty()) return error;
        if (open.empty()) {
          for (char c : text) {
            if (!IsSpace(c)) return At(pos_, "text outside the root element");
          }
        } else {
          (*elements)[open.back()].text += text;
        }
        pos_ = end;
        continue;
      }
      if (doc_.compare(pos_, 4, "<!--") == 0) {
        const std::size_t end = doc_.find("-->", pos_ + 4);
        if (end == std::string::npos) return At(pos_, "unclosed comment");
        if (doc_.substr(pos_ + 4, end - pos_ - 4).find("--") !=
            std::string::npos) {
          return At(pos_, "'--' inside a comment");
        }
        pos_ = end + 3;
        continue;
      }
      if (doc_.compare(pos_, 2, "<?") == 0) {
        if (pos_ != 0 && doc_.compare(pos_, 5, "<?xml") == 0 &&
            IsSpace(doc_[pos_ + 5])) {
          return At(pos_, "XML declaration not at the start");
        }
        const std::size_t end = doc_.find("?>", pos_ + 2);
        if (end == std::string::npos) return At(pos_, "unclosed <?");
        pos_ = end + 2;
        continue;
      }
      if (doc_.compare(pos_, 2, "<!") == 0) {
        return At(pos_, "DTD or CDATA (not expected)");
      }
      if (doc_.compare(pos_, 2, "</") == 0) {
        pos_ += 2;
        std::string name;
        std::string error = Name(&name);
        if (!error.empty()) return error;
        SkipSpace();
        if (pos_ >= doc_.size() || doc_[pos_] != '>') {
          return At(pos_, "expected '>' in end tag");
        }
        ++pos_;
        if (open.empty() || (*elements)[open.back()].name != name) {
          return At(
              pos_,
              "end tag </" + name + "> does not match " +
                  (open.empty() ? std::string("any open tag")
                                : "<" + (*elements)[open.back()].name + ">"));
        }
        open.pop_back();
        continue;
      }
      // A start tag.
      ++pos_;
      Element element;
      element.parent = open.empty() ? -1 : open.back();
      std::string error = Name(&element.name);
      if (!error.empty()) return error;
      bool self_closing = false;
      while (true) {
        const std::size_t before = pos_;
        SkipSpace();
        if (pos_ >= doc_.size()) return At(pos_, "unclosed start tag");
        if (doc_[pos_] == '>') {
          ++pos_;
          break;
        }
        if (doc_.compare(pos_, 2, "/>") == 0) {
          pos_ += 2;
          self_closing = true;
          break;
        }
        if (pos_ == before) return At(pos_, "expected space before attribute");
        std::string attribute;
        error = Name(&attribute);
        if (!error.empty()) return error;
        SkipSpace();
        if (pos_ >= doc_.size() || doc_[pos_] != '=') {
          return At(pos_, "expected '=' after attribute " + attribute);
        }
        ++pos_;
        SkipSpace();
        if (pos_ >= doc_.size() || (doc_[pos_] != '"' && doc_[pos_] != '\'')) {
          return At(pos_, "unquoted value of attribute " + attribute);
        }
        const char quote = doc_[pos_++];
        const std::size_t end = doc_.find(quote, pos_);
        if (end == std::string::npos) return At(pos_, "unclosed value");
        if (doc_.substr(pos_, end - pos_).find('<') != std::string::npos) {
          return At(pos_, "'<' in the value of attribute " + attribute);
        }
        std::string value;
        error = Decode(pos_, end, &value);
        if (!error.empty()) return error;
        if (!element.attributes.emplace(attribute, value).second) {
          return At(pos_, "attribute " + attribute + " repeated");
        }
        pos_ = end + 1;
      }
      if (open.empty()) {
        if (++roots > 1) return At(pos_, "a second root element");
      }
      elements->push_back(element);
      if (!self_closing) open.push_back(static_cast<int>(elements->size()) - 1);
    }
    if (!open.empty()) {
      return "unclosed element <" + (*elements)[open.back()].name + ">";
    }
    if (roots != 1) return "no root element";
    return "";
  }

 private:
  std::string At(std::size_t where, const std::string& what) const {
    return what + " at byte " + std::to_string(where) + ": '" +
           doc_.substr(where, 40) + "'";
  }
  void SkipSpace() {
    while (pos_ < doc_.size() && IsSpace(doc_[pos_])) ++pos_;
  }
  std::string Name(std::string* name) {
    if (pos_ >= doc_.size() || !IsNameStart(doc_[pos_])) {
      return At(pos_, "expected a name");
    }
    const std::size_t begin = pos_;
    while (pos_ < doc_.size() && IsNameChar(doc_[pos_])) ++pos_;
    *name = doc_.substr(begin, pos_ - begin);
    return "";
  }
  // Character data [begin, end) with entities decoded (as '?' for
  // character references, which the checks here do not need).
  std::string Decode(std::size_t begin, std::size_t end, std::string* out) {
    for (std::size_t i = begin; i < end; ++i) {
      if (doc_[i] == '>' && i >= 2 && doc_.compare(i - 2, 3, "]]>") == 0) {
        return At(i, "']]>' in character data");
      }
      if (doc_[i] != '&') {
        *out += doc_[i];
        continue;
      }
      const std::size_t semi = doc_.find(';', i);
      if (semi == std::string::npos || semi >= end) {
        return At(i, "'&' not starting an entity");
      }
      const std::string entity = doc_.substr(i + 1, semi - i - 1);
      static const std::map<std::string, char> kEntities = {{"amp", '&'},
                                                            {"lt", '<'},
                                                            {"gt", '>'},
                                                            {"quot", '"'},
                                                            {"apos", '\''}};
      const auto it = kEntities.find(entity);
      bool numeric = entity.size() > 1 && entity[0] == '#';
      if (numeric) {
        const bool hex = entity[1] == 'x';
        const std::string digits = entity.substr(hex ? 2 : 1);
        numeric =
            !digits.empty() &&
            digits.find_first_not_of(hex ? "0123456789abcdefABCDEF"
                                         : "0123456789") == std::string::npos;
      }
      if (it == kEntities.end() && !numeric) {
        return At(i, "unknown entity &" + entity + ";");
      }
      *out += it != kEntities.end() ? it->second : '?';
      i = semi;
    }
    return "";
  }

  const std::string& doc_;
  std::size_t pos_ = 0;
};

// The elements of `doc`, failing the test if it is not well-formed.
inline std::vector<Element> ParseXmlOrFail(const std::string& svg) {
  std::vector<Element> elements;
  const std::string error = XmlChecker(svg).Check(&elements);
  EXPECT_EQ(error, "") << "not well-formed XML";
  return elements;
}

inline std::string Attribute(const Element& e, const std::string& name) {
  const auto it = e.attributes.find(name);
  return it == e.attributes.end() ? std::string() : it->second;
}

// The fill an element is drawn with: its own, else its nearest ancestor's.
inline std::string EffectiveFill(const std::vector<Element>& elements, int i) {
  for (; i >= 0; i = elements[i].parent) {
    const std::string fill = Attribute(elements[i], "fill");
    if (!fill.empty()) return fill;
  }
  return "";
}

// The texts drawn with fill `fill` (their own or inherited).
inline std::vector<std::string> TextsFilled(
    const std::vector<Element>& elements, const std::string& fill) {
  std::vector<std::string> texts;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    if (elements[i].name == "text" &&
        EffectiveFill(elements, static_cast<int>(i)) == fill) {
      texts.push_back(elements[i].text);
    }
  }
  return texts;
}

// True if one of `texts` contains `s`.
inline bool AnyContains(const std::vector<std::string>& texts,
                        const std::string& s) {
  for (const std::string& t : texts) {
    if (t.find(s) != std::string::npos) return true;
  }
  return false;
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_SUPPORT_XML_CHECKER_H_
