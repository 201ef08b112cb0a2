#include "hexframe/io/read_inp.h"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "hexframe/io/element_loss.h"
#include "hexframe/util/error.h"

// Layout read: lines; a line starting with "**" is a comment, one starting
// with '*' a keyword line ("*NAME, KEY=VALUE, FLAG"), any other a data line of
// comma-separated fields. Keywords, option names and set names are
// case-insensitive (Abaqus folds them to upper case).

namespace hexframe {

namespace {

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return u;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string shown(std::string_view t) {
  std::string s(t.substr(0, 40));
  if (t.size() > 40) s += "...";
  return "\"" + s + "\"";
}

struct Field {
  std::string_view text;
  std::size_t offset = 0;  // of the first character, in the file
};

// The comma-separated fields of a data line, trimmed, with their offsets in
// the file. A line ending in ',' sets *continues and gives no empty last field.
std::vector<Field> split(std::string_view line, std::size_t line_offset, bool* continues) {
  std::vector<Field> f;
  const std::string_view body = trim(line);
  *continues = !body.empty() && body.back() == ',';
  std::size_t i = 0;
  for (;;) {
    std::size_t j = line.find(',', i);
    const bool last = j == std::string_view::npos;
    if (last) j = line.size();
    const std::string_view raw = line.substr(i, j - i);
    std::size_t lead = 0;
    while (lead < raw.size() && (raw[lead] == ' ' || raw[lead] == '\t')) ++lead;
    const std::string_view t = trim(raw);
    if (!(last && t.empty() && *continues)) f.push_back({t, line_offset + i + lead});
    if (last) break;
    i = j + 1;
  }
  return f;
}

struct Keyword {
  std::string name;                                     // upper case, no '*'
  std::vector<std::pair<std::string, std::string>> options;  // upper-case keys, values as written
  const std::string* option(const char* key) const {
    for (const auto& o : options)
      if (o.first == key) return &o.second;
    return nullptr;
  }
};

Keyword parse_keyword(std::string_view line) {
  Keyword k;
  std::size_t i = 1;
  std::size_t j = line.find(',', i);
  if (j == std::string_view::npos) j = line.size();
  k.name = upper(trim(line.substr(i, j - i)));
  while (j < line.size()) {
    i = j + 1;
    j = line.find(',', i);
    if (j == std::string_view::npos) j = line.size();
    const std::string_view opt = trim(line.substr(i, j - i));
    if (opt.empty()) continue;
    const std::size_t eq = opt.find('=');
    if (eq == std::string_view::npos)
      k.options.push_back({upper(opt), ""});
    else
      k.options.push_back({upper(trim(opt.substr(0, eq))), std::string(trim(opt.substr(eq + 1)))});
  }
  return k;
}

bool is_hex_type(const std::string& type) {
  return type.rfind("C3D8", 0) == 0 && (type.size() == 4 || type.find_first_of("0123456789", 4) == std::string::npos);
}

bool is_3d_type(const std::string& type) {
  for (const char* p : {"C3D", "DC3D", "F3D", "AC3D", "CCL", "SC8", "SC6", "COH3D", "GK3D"})
    if (type.rfind(p, 0) == 0) return true;
  return false;
}

class InpReader {
 public:
  InpReader(const std::string& bytes, const std::string& name) : b_(bytes), name_(name) {}

  HexMesh read() {
    auto src = std::make_shared<SourceFile>();
    src->path = name_;
    src->format = Format::Inp;
    src->bytes = b_;
    src_ = src.get();
    if (!b_.empty() && b_.back() != '\n')
      throw error_at_line(name_, count_lines(), "the last line has no line end (is the file truncated?)");
    std::size_t at = 0;
    long line = 0;
    while (at < b_.size()) {
      std::size_t end = b_.find('\n', at);
      const std::string_view text = std::string_view(b_).substr(at, end - at);
      ++line;
      handle_line(text, at, line);
      at = end + 1;
    }
    if (pending_continues_) throw error_at_line(name_, line, "the file ends inside a data line that continues (is it truncated?)");
    finish_element();
    if (nodes_ == 0) throw error_at_line(name_, line, "no *NODE data in the file");
    resolve();
    src->points = mesh_.points;
    for (const auto& [kind, n] : others_) note_other_element(*src, kind, n);
    mesh_.source = std::move(src);
    return std::move(mesh_);
  }

 private:
  enum class Block { None, Node, Element, Nset, Elset, Other };

  long count_lines() const {
    long n = 1;
    for (char c : b_) n += c == '\n';
    return n;
  }

  Error err(long line, const std::string& cause) const { return error_at_line(name_, line, cause); }

  long long parse_id(const Field& f, long line, const char* what) const {
    long long v = 0;
    const char* first = f.text.data();
    const char* last = first + f.text.size();
    const auto r = std::from_chars(first, last, v);
    if (f.text.empty() || r.ec != std::errc() || r.ptr != last)
      throw err(line, std::string("expected ") + what + " (an integer), found " + shown(f.text));
    return v;
  }

  double parse_coord(const Field& f, long line) const {
    double v = 0;
    const char* first = f.text.data();
    const char* last = first + f.text.size();
    if (first != last && *first == '+') ++first;
    const auto r = std::from_chars(first, last, v);
    if (f.text.empty() || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range) || r.ptr != last)
      throw err(line, "expected a coordinate (a number), found " + shown(f.text));
    if (r.ec == std::errc::result_out_of_range) v = std::strtod(std::string(first, last).c_str(), nullptr);
    if (!std::isfinite(v)) throw err(line, "coordinate " + shown(f.text) + " is not a finite number");
    return v;
  }

  void handle_line(std::string_view text, std::size_t offset, long line) {
    const std::string_view t = trim(text);
    if (t.rfind("**", 0) == 0) return;  // comment
    if (!t.empty() && t[0] == '*') {
      if (pending_continues_ && !(block_ == Block::Element && hex_block_))
        throw err(line, "a keyword line where the data line before it continues");
      finish_element();
      start_keyword(parse_keyword(t), line);
      return;
    }
    if (t.empty()) return;
    switch (block_) {
      case Block::Node: node_line(text, offset, line); break;
      case Block::Element: element_line(text, offset, line); break;
      case Block::Nset:
      case Block::Elset: set_line(text, offset, line); break;
      case Block::None: throw err(line, "data before the first keyword line");
      case Block::Other: break;
    }
  }

  void start_keyword(const Keyword& k, long line) {
    block_ = Block::Other;
    set_ = nullptr;
    generate_ = k.option("GENERATE") != nullptr;
    if (k.name == "NODE") {
      block_ = Block::Node;
      if (const std::string* s = k.option("NSET")) set_ = &nsets_[upper(*s)];
    } else if (k.name == "ELEMENT") {
      const std::string* type = k.option("TYPE");
      if (!type) throw err(line, "*ELEMENT without TYPE=");
      block_ = Block::Element;
      type_ = upper(*type);
      hex_block_ = is_hex_type(type_);
      quad_block_ = type_ == "SFM3D4";
      if (hex_block_) ++hex_tag_;
      if (const std::string* s = k.option("ELSET")) set_ = &elsets_[upper(*s)];
    } else if (k.name == "NSET" || k.name == "ELSET") {
      const bool nset = k.name == "NSET";
      const std::string* s = k.option(nset ? "NSET" : "ELSET");
      if (!s) throw err(line, "*" + k.name + " without " + k.name + "=");
      block_ = nset ? Block::Nset : Block::Elset;
      set_ = nset ? &nsets_[upper(*s)] : &elsets_[upper(*s)];
    }
  }

  void node_line(std::string_view text, std::size_t offset, long line) {
    bool cont = false;
    const std::vector<Field> f = split(text, offset, &cont);
    if (f.size() < 4) throw err(line, "a *NODE line needs an id and three coordinates (x, y, z)");
    const long long id = parse_id(f[0], line, "a node id");
    if (id <= 0 || id > INT_MAX) throw err(line, "node id " + std::to_string(id) + " is not a positive int");
    const Eigen::Vector3d p(parse_coord(f[1], line), parse_coord(f[2], line), parse_coord(f[3], line));
    const auto ins = node_index_.emplace(static_cast<int>(id), nodes_);
    if (!ins.second)
      throw err(line, "node " + std::to_string(id) + " is defined twice (parts with their own numbering are not supported)");
    mesh_.points.push_back(p);
    src_->coord_spans.push_back({f[1].offset, f[3].offset + f[3].text.size() - f[1].offset});
    if (set_) set_->push_back({id, line, {}, 0, 1});
    ++nodes_;
  }

  void element_line(std::string_view text, std::size_t offset, long line) {
    bool cont = false;
    const std::vector<Field> f = split(text, offset, &cont);
    if (!pending_continues_ && !element_.empty()) finish_element();
    if (element_.empty()) element_line_ = line;
    for (const Field& x : f) {
      if (x.text.empty()) throw err(line, "an empty field in an element line");
      element_.push_back(parse_id(x, line, element_.empty() ? "an element id" : "a node id"));
    }
    // A C3D8 element continues until it has its 8 nodes; others by a trailing ','.
    pending_continues_ = hex_block_ ? element_.size() < 9 : cont;
    if (hex_block_ && element_.size() > 9)
      throw err(line, "element " + std::to_string(element_[0]) + " of type " + type_ + " has " +
                          std::to_string(element_.size() - 1) + " nodes, not 8");
  }

  void finish_element() {
    if (element_.empty()) return;
    const long line = element_line_;
    if (hex_block_ && element_.size() != 9)
      throw err(line, "element " + std::to_string(element_[0]) + " of type " + type_ + " has " +
                          std::to_string(element_.size() - 1) + " nodes, not 8");
    const long long id = element_[0];
    if (id <= 0 || id > INT_MAX) throw err(line, "element id " + std::to_string(id) + " is not a positive int");
    Element e;
    e.line = line;
    for (std::size_t i = 1; i < element_.size(); ++i) e.nodes.push_back(node_of(element_[i], line, id));
    if (hex_block_) {
      std::array<int, 8> hex;
      for (int lv = 0; lv < 8; ++lv) hex[lv] = e.nodes[lv];
      e.hex = mesh_.nhexes();
      mesh_.hexes.push_back(hex);
      mesh_.hex_tags.push_back(hex_tag_);
    } else if (quad_block_) {
      if (e.nodes.size() != 4)
        throw err(line, "element " + std::to_string(id) + " of type SFM3D4 has " + std::to_string(e.nodes.size()) +
                            " nodes, not 4");
      mesh_.quads.push_back({e.nodes[0], e.nodes[1], e.nodes[2], e.nodes[3]});
      mesh_.quad_tags.push_back(0);
    } else {
      ++others_["elements of Abaqus type " + type_];
      if (is_3d_type(type_))
        for (int v : e.nodes) lock(v);
    }
    if (!element_index_.emplace(static_cast<int>(id), elements_.size()).second)
      throw err(line, "element " + std::to_string(id) + " is defined twice");
    elements_.push_back(std::move(e));
    if (set_) set_->push_back({id, line, {}, 0, 1});
    element_.clear();
    pending_continues_ = false;
  }

  int node_of(long long id, long line, long long element) const {
    const auto it = id > 0 && id <= INT_MAX ? node_index_.find(static_cast<int>(id)) : node_index_.end();
    if (it == node_index_.end())
      throw err(line, "element " + std::to_string(element) + " refers to node " + std::to_string(id) +
                          ", which no *NODE line before it defines");
    return it->second;
  }

  void lock(int v) {
    if (mesh_.locked.empty()) mesh_.locked.assign(mesh_.points.size(), 0);
    if (mesh_.locked.size() < mesh_.points.size()) mesh_.locked.resize(mesh_.points.size(), 0);
    mesh_.locked[v] = 1;
  }

  // Set data are kept as written (ids, names, GENERATE triples) and resolved
  // at the end, when every node, element and set is known.
  void set_line(std::string_view text, std::size_t offset, long line) {
    bool cont = false;
    const std::vector<Field> f = split(text, offset, &cont);
    if (generate_) {
      if (f.size() < 2 || f.size() > 3) throw err(line, "a GENERATE line needs first, last[, step]");
      const long long a = parse_id(f[0], line, "the first id");
      const long long b = parse_id(f[1], line, "the last id");
      const long long s = f.size() == 3 ? parse_id(f[2], line, "the step") : 1;
      if (a <= 0 || s <= 0 || b < a)
        throw err(line, "GENERATE " + std::to_string(a) + ", " + std::to_string(b) + ", " + std::to_string(s) +
                            " is not an increasing range");
      set_->push_back({a, line, {}, b, s});  // kept as a range: it may be huge (then refused)
      return;
    }
    for (const Field& x : f) {
      if (x.text.empty()) continue;
      if ((x.text[0] >= '0' && x.text[0] <= '9') || x.text[0] == '-') {
        set_->push_back({parse_id(x, line, "an id"), line, {}, 0, 1});
      } else {
        set_->push_back({0, line, upper(x.text), 0, 1});
      }
    }
  }

  // One id, a GENERATE range (id, id + step, ..., <= last), or a set name.
  struct Member {
    long long id = 0;  // 0 for a set name
    long line = 0;
    std::string set;
    long long last = 0;  // 0: the single id
    long long step = 1;
    long long count() const { return last == 0 ? 1 : (last - id) / step + 1; }
    long long at(long long k) const { return id + k * step; }
  };
  struct Element {
    std::vector<int> nodes;
    int hex = -1;
    long line = 0;
  };
  using Set = std::vector<Member>;

  // Locks the nodes of the sets named FIXED; checks every set's members.
  void resolve() {
    for (const auto& s : nsets_) check_set(s.second, true);
    for (const auto& s : elsets_) check_set(s.second, false);
    std::vector<std::string> seen;
    lock_nset("FIXED", seen, 0);
    seen.clear();
    lock_elset("FIXED", seen, 0);
    if (!mesh_.locked.empty()) mesh_.locked.resize(mesh_.points.size(), 0);
    bool any = false;
    for (auto l : mesh_.locked) any = any || l;
    if (!any) mesh_.locked.clear();
  }

  void check_set(const Set& s, bool nodes) const {
    for (const Member& m : s) {
      if (!m.set.empty()) {
        if (!(nodes ? nsets_ : elsets_).count(m.set) && !(nodes && elsets_.count(m.set)))
          throw err(m.line, "unknown set " + shown(m.set));
      } else {
        // Ids are unique: a range longer than the defined ones must name an undefined one.
        const long long defined = nodes ? nodes_ : static_cast<long long>(elements_.size());
        if (m.count() > defined)
          throw err(m.line, "the set names " + std::to_string(m.count()) + " " + (nodes ? "nodes" : "elements") +
                                ", more than the " + std::to_string(defined) + " defined");
        for (long long k = 0; k < m.count(); ++k) {
          const long long id = m.at(k);
          if (id <= 0 || id > INT_MAX ||
              (nodes ? !node_index_.count(static_cast<int>(id)) : !element_index_.count(static_cast<int>(id))))
            throw err(m.line, std::string(nodes ? "node " : "element ") + std::to_string(id) + " of a set is not defined");
        }
      }
    }
  }

  void lock_nset(const std::string& name, std::vector<std::string>& seen, int depth) {
    const auto it = nsets_.find(name);
    if (it == nsets_.end() || depth > 64) return;
    for (const std::string& s : seen)
      if (s == name) return;
    seen.push_back(name);
    for (const Member& m : it->second) {
      if (m.set.empty())
        for (long long k = 0; k < m.count(); ++k) lock(node_index_.at(static_cast<int>(m.at(k))));
      else if (nsets_.count(m.set)) lock_nset(m.set, seen, depth + 1);
      else lock_elset(m.set, seen, depth + 1);
    }
  }

  void lock_elset(const std::string& name, std::vector<std::string>& seen, int depth) {
    const auto it = elsets_.find(name);
    if (it == elsets_.end() || depth > 64) return;
    for (const std::string& s : seen)
      if (s == "E:" + name) return;
    seen.push_back("E:" + name);
    for (const Member& m : it->second) {
      if (m.set.empty()) {
        for (long long k = 0; k < m.count(); ++k)
          for (int v : elements_[element_index_.at(static_cast<int>(m.at(k)))].nodes) lock(v);
      } else {
        lock_elset(m.set, seen, depth + 1);
      }
    }
  }

  const std::string& b_;
  std::string name_;
  SourceFile* src_ = nullptr;
  HexMesh mesh_;
  Block block_ = Block::None;
  Set* set_ = nullptr;
  bool generate_ = false;
  std::string type_;
  bool hex_block_ = false;
  bool quad_block_ = false;  // SFM3D4 surface elements: boundary quads
  int hex_tag_ = 0;
  std::vector<long long> element_;  // id, node ids of the element being read
  long element_line_ = 0;
  bool pending_continues_ = false;
  int nodes_ = 0;
  std::unordered_map<int, int> node_index_;
  std::unordered_map<int, std::size_t> element_index_;
  std::vector<Element> elements_;
  std::unordered_map<std::string, Set> nsets_, elsets_;
  std::map<std::string, std::size_t> others_;  // non-hex elements per type, for SourceFile::other_elements
};

}  // namespace

HexMesh read_inp(const std::string& bytes, const std::string& name) {
  InpReader reader(bytes, name);
  return reader.read();
}

}  // namespace hexframe
