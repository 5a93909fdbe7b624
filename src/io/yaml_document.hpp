#pragma once
// Loading a YAML document that a person wrote (private to real::yaml and real::sim, which both
// read yaml-cpp trees): yaml-cpp accepts things a configuration must not, so every document is
// checked once, right after parsing, before anything reads it.
//  - A key written twice in one mapping: yaml-cpp keeps both and a lookup returns the first,
//    so the second (usually the one just edited) would be silently ignored.
//  - A key that is not a plain scalar (`? [1, 2]`, `{a: 1}: 2`): no field is named like that,
//    and converting it to a name throws a bare "bad conversion".
//  - More than one document (`---`): yaml-cpp's Load reads the first and drops the rest.
//  - Nesting beyond a few levels, and aliases that make a mapping contain itself
//    (`a: &x {b: *x}`) or multiply (a "billion laughs" document): our documents are at most
//    three levels deep and a few hundred nodes, so a bound on depth and on nodes visited
//    (aliases counted each time they are reached) stops both before they cost stack or memory.
// Every error names the source and, where yaml-cpp recorded one, the line.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "real/core/error.hpp"

namespace real::detail::yaml {

/// Bounds of a document (options and scenarios are <= 3 levels and a few hundred nodes).
struct DocumentLimits {
  int max_depth = 16;              ///< [levels] mappings and lists inside each other
  std::size_t max_nodes = 100000;  ///< [nodes] visited, an alias counting each time it is reached
};

/// " at line L" (1-based) of a yaml-cpp mark, or "" when yaml-cpp recorded none.
inline std::string atLine(const YAML::Mark& mark) {
  return mark.line >= 0 ? " at line " + std::to_string(mark.line + 1) : std::string();
}

namespace document {

/// Walks `node` (at `path`, "" for the root) and throws on the first problem of the list above.
inline void check(const YAML::Node& node, const std::string& path, int depth, std::size_t& visited,
                  const DocumentLimits& limits, const std::string& source) {
  if (++visited > limits.max_nodes) {
    throw Error(source + ": more than " + std::to_string(limits.max_nodes) +
                " YAML nodes (aliases counted each time they are used)" + atLine(node.Mark()));
  }
  if (!node.IsMap() && !node.IsSequence()) return;
  if (depth >= limits.max_depth) {
    throw Error(source + ": " + (path.empty() ? std::string("the document") : "key '" + path + "'") +
                " nests deeper than " + std::to_string(limits.max_depth) + " levels" + atLine(node.Mark()) +
                " (or an alias refers to a mapping that contains it)");
  }
  if (node.IsSequence()) {
    std::size_t i = 0;
    for (const YAML::Node& item : node) check(item, path + "[" + std::to_string(i++) + "]", depth + 1, visited, limits, source);
    return;
  }
  std::map<std::string, YAML::Mark> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) {
      throw Error(source + ": a key" + (path.empty() ? std::string() : " inside '" + path + "'") +
                  atLine(kv.first.Mark()) + " is a " + (kv.first.IsMap() ? "mapping" : kv.first.IsSequence() ? "list" : "null") +
                  "; keys must be plain names");
    }
    const std::string name = kv.first.Scalar();
    const std::string key = path.empty() ? name : path + "." + name;
    const auto [first, inserted] = seen.emplace(name, kv.first.Mark());
    if (!inserted) {
      const YAML::Mark& a = first->second;
      const YAML::Mark b = kv.first.Mark();
      const std::string lines = a.line >= 0 && b.line >= 0
                                    ? " (lines " + std::to_string(a.line + 1) + " and " + std::to_string(b.line + 1) + ")"
                                    : std::string();
      throw Error(source + ": key '" + key + "' appears twice" + lines + "; keep one");
    }
    check(kv.second, key, depth + 1, visited, limits, source);
  }
}

}  // namespace document

/// Throws real::Error naming `source` (e.g. "options YAML", "scenario 'f.yaml'") and the line
/// when `root` has a repeated or non-scalar key, nests too deep or has too many nodes.
inline void checkDocument(const YAML::Node& root, const std::string& source, const DocumentLimits& limits = {}) {
  std::size_t visited = 0;
  document::check(root, "", 0, visited, limits, source);
}

/// Parses `text` and checks it (checkDocument). Throws real::Error naming `source` and the line
/// on malformed YAML (yaml-cpp's own nesting limit included).
inline YAML::Node loadDocument(const std::string& text, const std::string& source, const DocumentLimits& limits = {}) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);  // YAML::Load would read the first and drop the rest unseen
  } catch (const YAML::DeepRecursion& e) {
    throw Error(source + ": nests deeper than " + std::to_string(e.depth() - 1) + " levels" + atLine(e.mark));
  } catch (const YAML::Exception& e) {
    throw Error(source + ": malformed YAML" + atLine(e.mark) + ": " + e.msg);
  }
  if (documents.size() > 1) {
    throw Error(source + ": holds " + std::to_string(documents.size()) + " YAML documents (separated by ---" +
                atLine(documents[1].Mark()) + "); it must be one");
  }
  const YAML::Node root = documents.empty() ? YAML::Node() : documents.front();
  checkDocument(root, source, limits);
  return root;
}

}  // namespace real::detail::yaml
