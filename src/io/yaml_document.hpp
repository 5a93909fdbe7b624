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
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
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

namespace document {

/// Records where each document starts; the content is read by YAML::Load afterwards.
struct DocumentStarts final : YAML::EventHandler {
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

/// Documents counted at most; more are reported as "this many or more".
constexpr int kMaxDocuments = 16;

}  // namespace document

/// Parses `text` and checks it (checkDocument). Throws real::Error naming `source` and the line
/// on malformed YAML (yaml-cpp's own nesting limit included) and on more than one document.
/// The documents are counted with yaml-cpp's event parser, at most kMaxDocuments of them:
/// YAML::LoadAll, which would read them all, never ends on some malformed input (yaml-cpp 0.7
/// produces empty documents without end from a 64-byte file; found by fuzzing,
/// fuzz/regressions/options_yaml/endless_documents.yaml).
inline YAML::Node loadDocument(const std::string& text, const std::string& source, const DocumentLimits& limits = {}) {
  YAML::Node root;
  document::DocumentStarts documents;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    for (int n = 0; n < document::kMaxDocuments && parser.HandleNextDocument(documents); ++n) {
    }
    if (documents.starts.size() == 1) root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw Error(source + ": nests deeper than " + std::to_string(e.depth() - 1) + " levels" + atLine(e.mark));
  } catch (const YAML::Exception& e) {
    throw Error(source + ": malformed YAML" + atLine(e.mark) + ": " + e.msg);
  }
  if (documents.starts.size() > 1) {
    const std::size_t n = documents.starts.size();
    const std::string count = n >= static_cast<std::size_t>(document::kMaxDocuments) ? std::to_string(n) + " or more" : std::to_string(n);
    throw Error(source + ": holds " + count + " YAML documents (separated by ---" + atLine(documents.starts[1]) +
                "); it must be one");
  }
  checkDocument(root, source, limits);
  return root;
}

}  // namespace real::detail::yaml
