// The picture tests' XML well-formedness checker (xml_check.h).
#include "tests/services/xml_check.h"

#include <cctype>
#include <sstream>
#include <stdexcept>

namespace spingrasp::testing {

namespace {

class Parser {
 public:
  explicit Parser(const std::string& s) : s_(s) {}

  XmlElement Document() {
    if (s_.compare(0, 5, "<?xml") == 0) {
      const size_t end = s_.find("?>");
      if (end == std::string::npos) Fail("unterminated declaration");
      i_ = end + 2;
    }
    SkipMisc();
    if (!Peek('<')) Fail("no root element");
    XmlElement root = Element();
    SkipMisc();
    if (i_ != s_.size()) Fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void Fail(const std::string& why) const {
    std::ostringstream o;
    o << "XML: " << why << " at offset " << i_;
    throw std::runtime_error(o.str());
  }
  bool Peek(char c) const { return i_ < s_.size() && s_[i_] == c; }
  bool StartsWith(const char* p) const { return s_.compare(i_, std::char_traits<char>::length(p), p) == 0; }
  void SkipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  void Comment() {
    const size_t end = s_.find("-->", i_ + 4);
    if (end == std::string::npos) Fail("unterminated comment");
    if (s_.substr(i_ + 4, end - i_ - 4).find("--") != std::string::npos) Fail("'--' inside a comment");
    i_ = end + 3;
  }
  void SkipMisc() {
    for (;;) {
      SkipSpace();
      if (StartsWith("<!--")) {
        Comment();
      } else {
        return;
      }
    }
  }
  static bool NameStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':'; }
  static bool NameChar(char c) {
    return NameStart(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
  }
  std::string Name() {
    if (i_ >= s_.size() || !NameStart(s_[i_])) Fail("expected a name");
    const size_t b = i_;
    while (i_ < s_.size() && NameChar(s_[i_])) ++i_;
    return s_.substr(b, i_ - b);
  }
  void CheckChar(char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 && c != '\t' && c != '\n' && c != '\r') Fail("control character not allowed in XML");
  }
  // At '&': the entity's replacement.
  std::string Reference() {
    const size_t end = s_.find(';', i_);
    if (end == std::string::npos || end - i_ > 12) Fail("unterminated entity reference");
    const std::string ref = s_.substr(i_ + 1, end - i_ - 1);
    i_ = end + 1;
    if (ref == "amp") return "&";
    if (ref == "lt") return "<";
    if (ref == "gt") return ">";
    if (ref == "quot") return "\"";
    if (ref == "apos") return "'";
    if (ref.size() > 1 && ref[0] == '#') {
      const bool hex = ref[1] == 'x';
      const std::string digits = ref.substr(hex ? 2 : 1);
      if (digits.empty()) Fail("empty character reference");
      for (char c : digits) {
        if (!(hex ? std::isxdigit(static_cast<unsigned char>(c)) : std::isdigit(static_cast<unsigned char>(c)))) {
          Fail("bad character reference &" + ref + ";");
        }
      }
      const long v = std::stol(digits, nullptr, hex ? 16 : 10);
      if (v == 0x9 || v == 0xA || v == 0xD || (v >= 0x20 && v < 0x7f)) return std::string(1, static_cast<char>(v));
      if (v >= 0x7f && v <= 0x10FFFF) return "?";
      Fail("character reference to a character XML does not allow");
    }
    Fail("unknown entity &" + ref + ";");
  }
  std::string AttributeValue() {
    if (!Peek('"') && !Peek('\'')) Fail("attribute value not quoted");
    const char q = s_[i_++];
    std::string v;
    while (i_ < s_.size() && s_[i_] != q) {
      if (s_[i_] == '<') Fail("'<' in an attribute value");
      if (s_[i_] == '&') {
        v += Reference();
      } else {
        CheckChar(s_[i_]);
        v += s_[i_++];
      }
    }
    if (i_ >= s_.size()) Fail("unterminated attribute value");
    ++i_;
    return v;
  }
  XmlElement Element() {
    ++i_;  // '<'
    XmlElement e;
    e.name = Name();
    for (;;) {
      const size_t before = i_;
      SkipSpace();
      if (StartsWith("/>")) {
        i_ += 2;
        return e;
      }
      if (Peek('>')) {
        ++i_;
        break;
      }
      if (i_ == before) Fail("expected white space before an attribute");
      std::string key = Name();
      SkipSpace();
      if (!Peek('=')) Fail("attribute '" + key + "' without '='");
      ++i_;
      SkipSpace();
      std::string value = AttributeValue();
      if (e.Attribute(key)) Fail("duplicate attribute '" + key + "'");
      e.attributes.emplace_back(std::move(key), std::move(value));
    }
    for (;;) {
      if (i_ >= s_.size()) Fail("element <" + e.name + "> not closed");
      if (StartsWith("</")) {
        i_ += 2;
        const std::string closing = Name();
        if (closing != e.name) Fail("</" + closing + "> closes <" + e.name + ">");
        SkipSpace();
        if (!Peek('>')) Fail("expected '>'");
        ++i_;
        return e;
      }
      if (StartsWith("<!--")) {
        Comment();
      } else if (StartsWith("<![CDATA[")) {
        const size_t end = s_.find("]]>", i_);
        if (end == std::string::npos) Fail("unterminated CDATA");
        e.text += s_.substr(i_ + 9, end - i_ - 9);
        i_ = end + 3;
      } else if (Peek('<')) {
        e.children.push_back(Element());
      } else if (Peek('&')) {
        e.text += Reference();
      } else {
        if (StartsWith("]]>")) Fail("']]>' in character data");
        CheckChar(s_[i_]);
        e.text += s_[i_++];
      }
    }
  }

  const std::string& s_;
  size_t i_ = 0;
};

void Collect(const XmlElement& e, const std::string& cls, const std::string& name,
             std::vector<const XmlElement*>* out) {
  if ((!cls.empty() && e.HasClass(cls)) || (!name.empty() && e.name == name)) out->push_back(&e);
  for (const XmlElement& c : e.children) Collect(c, cls, name, out);
}

}  // namespace

const std::string* XmlElement::Attribute(const std::string& key) const {
  for (const auto& [k, v] : attributes) {
    if (k == key) return &v;
  }
  return nullptr;
}

bool XmlElement::HasClass(const std::string& cls) const {
  const std::string* c = Attribute("class");
  if (!c) return false;
  std::istringstream words(*c);
  std::string w;
  while (words >> w) {
    if (w == cls) return true;
  }
  return false;
}

XmlElement ParseXml(const std::string& document) { return Parser(document).Document(); }

std::vector<const XmlElement*> FindByClass(const XmlElement& root, const std::string& cls) {
  std::vector<const XmlElement*> out;
  Collect(root, cls, "", &out);
  return out;
}

std::vector<const XmlElement*> FindByName(const XmlElement& root, const std::string& name) {
  std::vector<const XmlElement*> out;
  Collect(root, "", name, &out);
  return out;
}

}  // namespace spingrasp::testing
