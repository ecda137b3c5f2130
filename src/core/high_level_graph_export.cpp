// GraphViz dot and JSON export of the HighLevelGraph, written by hand: the
// core depends on Eigen and spdlog only, and both formats are small.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "omnimapper/core/graph/high_level_graph.h"

namespace omnimapper::core {

std::string jsonEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size() + 2);
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          // Other control characters have no short escape in JSON.
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += ch;  // UTF-8 bytes pass through unchanged
        }
    }
  }
  return out;
}

namespace {

std::string quoted(const std::string& s) { return "\"" + jsonEscape(s) + "\""; }

// JSON has no NaN/Inf; %.17g round-trips every double.
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string vectorJson(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? "," : "") + number(v[i]);
  return s + "]";
}

// Row-major nested arrays.
std::string matrixJson(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    s += r ? ",[" : "[";
    for (Eigen::Index c = 0; c < m.cols(); ++c) s += (c ? "," : "") + number(m(r, c));
    s += "]";
  }
  return s + "]";
}

std::string timeRangeJson(const TimeRange& t) {
  return "{\"start_ns\":" + std::to_string(t.start.nanoseconds()) +
         ",\"end_ns\":" + std::to_string(t.end.nanoseconds()) + "}";
}

// A dot string literal: quotes and backslashes escaped; newlines as \n, which
// GraphViz renders as a centred line break.
std::string dotQuoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

void HighLevelGraph::writeJson(std::ostream& os) const {
  os << "{\n  \"vertices\": [";
  bool first = true;
  for (const auto& [key, v] : vertices_) {
    os << (first ? "\n    " : ",\n    ");
    first = false;
    os << "{\"key\":" << quoted(key.toString()) << ",\"type\":" << quoted(v.type.name())
       << ",\"estimate\":" << vectorJson(v.estimate.value())
       << ",\"optimisable\":" << (v.optimisable ? "true" : "false");
    if (v.time) os << ",\"time_ns\":" << v.time->nanoseconds();
    os << "}";
  }
  os << "\n  ],\n  \"edges\": [";
  first = true;
  for (const auto& [id, e] : edges_) {
    os << (first ? "\n    " : ",\n    ");
    first = false;
    os << "{\"id\":" << id << ",\"type\":" << quoted(e.factor_type)
       << ",\"plugin\":" << quoted(e.plugin) << ",\"vertices\":[";
    for (std::size_t k = 0; k < e.vertices.size(); ++k) {
      os << (k ? "," : "") << quoted(e.vertices[k].toString());
    }
    os << "],\"measurement\":" << vectorJson(e.measurement)
       << ",\"covariance\":" << matrixJson(e.covariance) << ",\"source_elements\":[";
    for (std::size_t k = 0; k < e.source_elements.size(); ++k) {
      os << (k ? "," : "") << e.source_elements[k];
    }
    os << "],\"time\":" << timeRangeJson(e.time)
       << ",\"loop_closure\":" << (e.loop_closure ? "true" : "false") << "}";
  }
  os << "\n  ],\n  \"clusters\": [";
  first = true;
  for (const auto& [t, c] : clusters_) {
    os << (first ? "\n    " : ",\n    ");
    first = false;
    os << "{\"time\":" << timeRangeJson(c.time) << ",\"keys\":[";
    for (std::size_t k = 0; k < c.keys.size(); ++k)
      os << (k ? "," : "") << quoted(c.keys[k].toString());
    os << "]}";
  }
  os << "\n  ]\n}\n";
}

std::string HighLevelGraph::toJson() const {
  std::ostringstream os;
  writeJson(os);
  return os.str();
}

void HighLevelGraph::writeDot(std::ostream& os) const {
  os << "graph omnimapper {\n  node [shape=ellipse, fontsize=10];\n";
  // Clustered vertices inside subgraphs (dot draws a box per "cluster_*").
  std::set<Key> clustered;
  std::size_t ci = 0;
  for (const auto& [t, c] : clusters_) {
    os << "  subgraph cluster_" << ci++
       << " {\n    label=" << dotQuoted("t=" + c.time.start.toString())
       << ";\n    style=rounded;\n";
    for (Key k : c.keys) {
      if (vertices_.count(k) == 0 || !clustered.insert(k).second) continue;
      os << "    " << dotQuoted(k.toString()) << ";\n";
    }
    os << "  }\n";
  }
  for (const auto& [key, v] : vertices_) {
    os << "  " << dotQuoted(key.toString())
       << " [label=" << dotQuoted(key.toString() + "\n" + v.type.name());
    if (!v.optimisable) os << ", style=filled, fillcolor=lightgrey";
    os << "];\n";
  }
  for (const auto& [id, e] : edges_) {
    const std::string label = e.plugin + "\n" + e.factor_type;
    const std::string color = e.loop_closure ? "red" : "black";
    if (e.vertices.size() == 2) {
      os << "  " << dotQuoted(e.vertices[0].toString()) << " -- "
         << dotQuoted(e.vertices[1].toString()) << " [label=" << dotQuoted(label)
         << ", color=" << color << "];\n";
      continue;
    }
    const std::string f = dotQuoted("f" + std::to_string(id));
    os << "  " << f << " [shape=point, xlabel=" << dotQuoted(label) << "];\n";
    for (Key k : e.vertices) {
      os << "  " << f << " -- " << dotQuoted(k.toString()) << " [color=" << color << "];\n";
    }
  }
  os << "}\n";
}

std::string HighLevelGraph::toDot() const {
  std::ostringstream os;
  writeDot(os);
  return os.str();
}

}  // namespace omnimapper::core
