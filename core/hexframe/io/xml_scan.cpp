#include "hexframe/io/xml_scan.h"

namespace hexframe {

std::string xml_quoted(std::string_view t) {
  std::string s(t.substr(0, 40));
  if (t.size() > 40) s += "...";
  return "\"" + s + "\"";
}

long XmlScanner::line_at(std::size_t off) {
  if (off < line_off_) {
    line_off_ = 0;
    line_no_ = 1;
  }
  for (; line_off_ < off && line_off_ < b_.size(); ++line_off_)
    if (b_[line_off_] == '\n') ++line_no_;
  return line_no_;
}

// The next tag at or after pos_; false at the end of the bytes.
bool XmlScanner::next_tag(XmlTag& t) {
  for (;;) {
    const std::size_t lt = b_.find('<', pos_);
    if (lt == std::string::npos) {
      pos_ = b_.size();
      return false;
    }
    if (skip_markup(lt)) continue;
    read_tag(lt, t);
    pos_ = t.end;
    return true;
  }
}

// Steps pos_ over a comment or a declaration (<?...>, <!...>) at `lt`;
// false when there is none.
bool XmlScanner::skip_markup(std::size_t lt) {
  if (b_.compare(lt, 4, "<!--") == 0) {
    const std::size_t e = b_.find("-->", lt + 4);
    if (e == std::string::npos) truncated(lt, "a comment");
    pos_ = e + 3;
    return true;
  }
  if (b_.compare(lt, 2, "<?") == 0 || b_.compare(lt, 2, "<!") == 0) {
    const std::size_t e = b_.find('>', lt + 2);
    if (e == std::string::npos) truncated(lt, "a declaration");
    pos_ = e + 1;
    return true;
  }
  return false;
}

// The element tag that opens at `lt`: its name, attributes and end.
void XmlScanner::read_tag(std::size_t lt, XmlTag& t) {
  t = XmlTag();
  t.begin = lt;
  std::size_t i = lt + 1;
  if (i < b_.size() && b_[i] == '/') {
    t.closing = true;
    ++i;
  }
  const std::size_t n0 = i;
  while (i < b_.size() && !xml_space(b_[i]) && b_[i] != '>' && b_[i] != '/') ++i;
  t.name = std::string_view(b_).substr(n0, i - n0);
  if (t.name.empty() && i < b_.size()) throw err(lt, "a tag without a name");
  for (;;) {
    while (i < b_.size() && xml_space(b_[i])) ++i;
    if (i >= b_.size()) truncated(lt, "the tag <" + std::string(t.name.substr(0, 40)) + ">");
    if (b_[i] == '>') {
      t.end = i + 1;
      return;
    }
    if (b_[i] == '/') {
      if (i + 1 >= b_.size()) truncated(lt, "a tag");
      if (b_[i + 1] != '>') throw err(i, "expected \"/>\"");
      t.self_closing = true;
      t.end = i + 2;
      return;
    }
    if (t.closing) throw err(i, "attributes in the closing tag </" + std::string(t.name.substr(0, 40)) + ">");
    i = read_attr(lt, i, t);
  }
}

// The attribute name="value" (or 'value') at `i` in the tag at `lt`,
// appended to t.attrs; returns the offset after its closing quote.
std::size_t XmlScanner::read_attr(std::size_t lt, std::size_t i, XmlTag& t) {
  const std::size_t a0 = i;
  while (i < b_.size() && !xml_space(b_[i]) && b_[i] != '=' && b_[i] != '>' && b_[i] != '/') ++i;
  XmlAttr a;
  a.name = std::string_view(b_).substr(a0, i - a0);
  while (i < b_.size() && xml_space(b_[i])) ++i;
  if (i >= b_.size()) truncated(lt, "a tag");
  if (b_[i] != '=' || a.name.empty())
    throw err(a0, "expected name=\"value\" in <" + std::string(t.name.substr(0, 40)) + ">");
  ++i;
  while (i < b_.size() && xml_space(b_[i])) ++i;
  if (i >= b_.size()) truncated(lt, "a tag");
  const char q = b_[i];
  if (q != '"' && q != '\'') throw err(i, "attribute " + xml_quoted(a.name) + " has no quoted value");
  const std::size_t e = b_.find(q, i + 1);
  if (e == std::string::npos) truncated(i, "an attribute value");
  a.value = std::string_view(b_).substr(i + 1, e - i - 1);
  a.value_offset = i + 1;
  t.attrs.push_back(a);
  return e + 1;
}

}  // namespace hexframe
