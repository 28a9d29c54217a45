// A small, strict XML 1.0 well-formedness checker and tree for the picture tests: elements, quoted
// attributes (no duplicates), the five predefined entities and character references, comments, one
// declaration, one root element. No DTDs, no namespaces beyond keeping the names. Written apart from
// the SVG writer so that its acceptance is an independent check.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace spingrasp::testing {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // values with entities resolved
  std::vector<XmlElement> children;
  std::string text;  // the element's own character data, entities resolved
  const std::string* Attribute(const std::string& key) const;
  bool HasClass(const std::string& cls) const;
};

// Throws std::runtime_error "XML: <why> at offset <n>" for a document that is not well-formed.
XmlElement ParseXml(const std::string& document);

// Every element (the root included) with the given class, in document order.
std::vector<const XmlElement*> FindByClass(const XmlElement& root, const std::string& cls);
// Every element (the root included) with the given name, in document order.
std::vector<const XmlElement*> FindByName(const XmlElement& root, const std::string& name);

}  // namespace spingrasp::testing
