// Parser and tape construction: recursive descent straight into a hash-consed SSA tape.
#include "lisse/implicit/tape.hpp"

#include <pthread.h>

#include <cfenv>
#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <cctype>
#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace lisse::implicit {
namespace {

const char* opName(Op op) {
  static const char* names[] = {"const", "var", "add", "sub", "mul", "div", "neg", "square",
                                "sqrt", "exp", "log", "sin", "cos", "tan", "abs", "min", "max",
                                "powi", "pow"};
  return names[static_cast<int>(op)];
}

bool binary(Op op) { return !isUnary(op) && op != Op::Const && op != Op::Var; }

// The parser recurses once per nesting level (parentheses, unary signs, powers, function
// arguments). Two bounds keep it off the end of the stack: a fixed depth, and the stack the
// calling thread has left (threads may have small stacks; 64 KiB are kept for the error path).
constexpr int kMaxNesting = 2000;
constexpr size_t kStackReserve = 64 << 10;

// Lowest address the parser may reach on this thread's stack (0 if unknown: depth bound only).
uintptr_t stackFloor() {
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0) return 0;
  void* base = nullptr;
  size_t size = 0;
  const int rc = pthread_attr_getstack(&attr, &base, &size);
  pthread_attr_destroy(&attr);
  if (rc != 0 || size <= kStackReserve) return 0;
  return reinterpret_cast<uintptr_t>(base) + kStackReserve;
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& vars, Tape& tape)
      : s_(text), vars_(vars), tape_(tape), stackFloor_(stackFloor()) {}

  int32_t parse() {
    skip();
    if (pos_ >= s_.size()) fail("empty expression", 0);
    int32_t r = expr();
    skip();
    if (pos_ < s_.size()) fail(std::string("unexpected '") + s_[pos_] + "'", pos_);
    return r;
  }

 private:
  // The message shows the text around the column (at most 60 characters before it and 20
  // after, "..." where cut): a Function built from thousands of solids is megabytes of text,
  // all of which the message once repeated.
  [[noreturn]] void fail(const std::string& what, size_t at) const {
    const size_t from = at > 60 ? at - 60 : 0, to = std::min(s_.size(), at + 20);
    const std::string before = from > 0 ? "..." : "", after = to < s_.size() ? "..." : "";
    std::ostringstream o;
    o << "expression: " << what << " at column " << at + 1 << "\n  " << before
      << s_.substr(from, to - from) << after << "\n  " << std::string(before.size() + at - from, ' ')
      << "^";
    throw std::invalid_argument(o.str());
  }
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool accept(const char* tok) {
    skip();
    size_t n = std::strlen(tok);
    if (s_.compare(pos_, n, tok) == 0) {
      pos_ += n;
      return true;
    }
    return false;
  }
  void expect(char c) {
    skip();
    if (pos_ >= s_.size()) fail(std::string("expected '") + c + "' but the expression ended", pos_);
    if (s_[pos_] != c) fail(std::string("expected '") + c + "'", pos_);
    ++pos_;
  }

  int32_t expr() {
    int32_t a = term();
    for (;;) {
      skip();
      if (accept("+")) a = bin(Op::Add, a, term());
      else if (accept("-")) a = bin(Op::Sub, a, term());
      else return a;
    }
  }
  int32_t term() {
    int32_t a = factor();
    for (;;) {
      skip();
      if (pos_ + 1 < s_.size() && s_[pos_] == '*' && s_[pos_ + 1] == '*') return a;  // power
      if (accept("*")) a = bin(Op::Mul, a, factor());
      else if (accept("/")) a = bin(Op::Div, a, factor());
      else return a;
    }
  }
  // Counts one nesting level for the lifetime of a factor() call.
  struct Nesting {
    explicit Nesting(Parser& p) : p_(p) {
      // The frame address, not a local's: sanitizers may move locals off the stack.
      const bool stackLow = reinterpret_cast<uintptr_t>(__builtin_frame_address(0)) < p.stackFloor_;
      if (++p.depth_ > kMaxNesting || stackLow)
        p.fail("nested too deeply (more than " +
                   std::to_string(stackLow ? p.depth_ : kMaxNesting) +
                   " levels of parentheses, signs, powers or function calls)",
               p.pos_);
    }
    ~Nesting() { --p_.depth_; }
    Parser& p_;
  };

  int32_t factor() {
    Nesting nesting(*this);
    skip();
    if (accept("-")) return neg(factor());
    if (accept("+")) return factor();
    return power();
  }
  int32_t power() {
    int32_t base = primary();
    skip();
    if (accept("**") || accept("^")) return pow(base, factor());
    return base;
  }
  int32_t primary() {
    skip();
    if (pos_ >= s_.size()) fail("expected a number, name or '(' but the expression ended", pos_);
    char c = s_[pos_];
    if (c == '(') {
      ++pos_;
      int32_t r = expr();
      expect(')');
      return r;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return number();
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t start = pos_;
      while (pos_ < s_.size() &&
             (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
        ++pos_;
      std::string name = s_.substr(start, pos_ - start);
      size_t v = vars_.find(name);
      if (name.size() == 1 && v != std::string::npos)
        return tape_.add({Op::Var, static_cast<int32_t>(v), 0});
      if (name == "pi") return tape_.addConst(M_PI, std::nextafter(M_PI, -INFINITY),
                                              std::nextafter(M_PI, INFINITY));
      if (name == "e") return tape_.addConst(M_E, std::nextafter(M_E, -INFINITY),
                                             std::nextafter(M_E, INFINITY));
      static const std::map<std::string, Op> fns = {
          {"sqrt", Op::Sqrt}, {"exp", Op::Exp}, {"log", Op::Log}, {"sin", Op::Sin},
          {"cos", Op::Cos},   {"tan", Op::Tan}, {"abs", Op::Abs}, {"min", Op::Min},
          {"max", Op::Max},   {"pow", Op::Pow}};
      auto it = fns.find(name);
      if (it == fns.end()) {
        std::string known = "variables " + std::string(vars_) +
                            ", constants pi e, functions sqrt exp log sin cos tan abs min max pow";
        fail("unknown name '" + name + "' (known: " + known + ")", start);
      }
      skip();
      if (pos_ >= s_.size() || s_[pos_] != '(') fail("expected '(' after " + name, pos_);
      ++pos_;
      int32_t a = expr();
      if (it->second == Op::Min || it->second == Op::Max || it->second == Op::Pow) {
        expect(',');
        int32_t b = expr();
        // min/max of more arguments: min(a, b, c) = min(min(a, b), c)
        int32_t r = it->second == Op::Pow ? pow(a, b) : bin(it->second, a, b);
        while (it->second != Op::Pow && accept(",")) r = bin(it->second, r, expr());
        expect(')');
        return r;
      }
      expect(')');
      return un(it->second, a);
    }
    fail(std::string("unexpected '") + c + "'", pos_);
  }
  int32_t number() {
    size_t start = pos_;
    while (pos_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '.'))
      ++pos_;
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      size_t save = pos_++;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
      if (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
        while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      } else {
        pos_ = save;  // "2e" is 2 times the constant e? no: reject a dangling exponent
        fail("malformed number exponent", save);
      }
    }
    std::string text = s_.substr(start, pos_ - start);
    if (text == "." || std::count(text.begin(), text.end(), '.') > 1)
      fail("malformed number '" + text + "'", start);
    // glibc's strtod honours the rounding mode: the enclosure of the decimal value.
    int old = std::fegetround();
    std::fesetround(FE_DOWNWARD);
    double lo = std::strtod(text.c_str(), nullptr);
    std::fesetround(FE_UPWARD);
    double hi = std::strtod(text.c_str(), nullptr);
    std::fesetround(FE_TONEAREST);
    double v = std::strtod(text.c_str(), nullptr);
    std::fesetround(old);
    if (!std::isfinite(v)) fail("number out of range '" + text + "'", start);
    // a literal with a non-zero digit read as 0: '1e-600' made x^2 + y^2 - 1e-600 the point 0
    const std::string mantissa = text.substr(0, text.find_first_of("eE"));
    if (v == 0 && mantissa.find_first_of("123456789") != std::string::npos)
      fail("number '" + text + "' underflows to 0 in double precision", start);
    return tape_.addConst(v, lo, hi);
  }

  bool isConst(int32_t i, double* value) const {
    const Clause& c = tape_.clauses()[i];
    if (c.op != Op::Const) return false;
    if (tape_.constLo()[c.a] != tape_.constHi()[c.a]) return false;
    *value = tape_.constValue()[c.a];
    return true;
  }
  int32_t neg(int32_t a) {
    const Clause& c = tape_.clauses()[a];
    if (c.op == Op::Const)
      return tape_.addConst(-tape_.constValue()[c.a], -tape_.constHi()[c.a], -tape_.constLo()[c.a]);
    return tape_.add({Op::Neg, a, 0});
  }
  int32_t un(Op op, int32_t a) { return tape_.add({op, a, 0}); }
  int32_t bin(Op op, int32_t a, int32_t b) {
    if (op == Op::Mul && a == b) return tape_.add({Op::Square, a, 0});
    if ((op == Op::Add || op == Op::Mul) && a > b) std::swap(a, b);  // commutative: canonical operand order for hash-consing
    return tape_.add({op, a, b});
  }
  int32_t pow(int32_t a, int32_t b) {
    double n;
    if (isConst(b, &n) && n == std::floor(n) && std::fabs(n) <= 1024) {
      int k = static_cast<int>(std::fabs(n));
      int32_t r;
      if (k == 0) r = tape_.addConst(1.0, 1.0, 1.0);
      else if (k == 1) r = a;
      else if (k == 2) r = tape_.add({Op::Square, a, 0});
      else r = tape_.add({Op::PowInt, a, k});
      if (n < 0) r = bin(Op::Div, tape_.addConst(1.0, 1.0, 1.0), r);
      return r;
    }
    return tape_.add({Op::Pow, a, b});
  }

  const std::string& s_;
  const std::string& vars_;
  Tape& tape_;
  uintptr_t stackFloor_;
  int depth_ = 0;
  size_t pos_ = 0;
};

}  // namespace

namespace {

// Clause and constant indexes stay below this (2^28 clauses: a text of several 100 MB), so that
// (op, a, b) packs injectively into 64 bits.
constexpr size_t kMaxClauses = size_t(1) << 28;

uint64_t mix(uint64_t k) {  // splitmix64's finaliser: the slot of a key
  k ^= k >> 30, k *= 0xbf58476d1ce4e5b9ull;
  k ^= k >> 27, k *= 0x94d049bb133111ebull;
  return k ^ (k >> 31);
}

template <class Slot>
void grow(std::vector<Slot>& slots) {
  std::vector<Slot> old(slots.empty() ? 1024 : 2 * slots.size(), Slot{0, -1});
  old.swap(slots);
  const size_t m = slots.size() - 1;
  for (const Slot& o : old) {
    if (o.index < 0) continue;
    size_t at = mix(o.key) & m;
    while (slots[at].index >= 0) at = (at + 1) & m;
    slots[at] = o;
  }
}

}  // namespace

int32_t Tape::add(Clause c) {
  // An equal clause among the last 4097 is reused (the window the former backward scan had,
  // so the same tapes); the index finds the latest equal clause in O(1) instead of that scan,
  // which cost seconds on expressions of a few 100,000 terms.
  const size_t n = clauses_.size();
  if (n >= kMaxClauses)
    throw std::invalid_argument("expression: too large (more than 2^28 operations)");
  const uint64_t key = (uint64_t(static_cast<uint8_t>(c.op)) << 56) |
                       (uint64_t(static_cast<uint32_t>(c.a) & 0x0fffffff) << 28) |
                       (uint64_t(static_cast<uint32_t>(c.b)) & 0x0fffffff);
  if (2 * (clauseUsed_ + 1) > clauseSlots_.size()) grow(clauseSlots_);
  const size_t m = clauseSlots_.size() - 1;
  size_t at = mix(key) & m;
  while (clauseSlots_[at].index >= 0 && clauseSlots_[at].key != key) at = (at + 1) & m;
  Slot& slot = clauseSlots_[at];
  if (slot.index >= 0 && n - static_cast<size_t>(slot.index) <= 4097) return slot.index;
  if (slot.index < 0) ++clauseUsed_;
  clauses_.push_back(c);
  slot = Slot{key, static_cast<int32_t>(n)};
  return static_cast<int32_t>(n);
}

int32_t Tape::addConst(double value, double lo, double hi) {
  // Constants are unique by bit pattern (value, lo, hi): found by a hash of the value's bits,
  // equal values with other bounds probed on, instead of a scan of all constants.
  uint64_t key;
  std::memcpy(&key, &value, 8);
  if (2 * (constUsed_ + 1) > constSlots_.size()) grow(constSlots_);
  const size_t m = constSlots_.size() - 1;
  size_t at = mix(key) & m;
  for (; constSlots_[at].index >= 0; at = (at + 1) & m) {
    const int32_t k = constSlots_[at].index;
    if (constSlots_[at].key == key && std::memcmp(&constLo_[k], &lo, 8) == 0 &&
        std::memcmp(&constHi_[k], &hi, 8) == 0)
      return add({Op::Const, k, 0});
  }
  const int32_t k = static_cast<int32_t>(constValue_.size());
  constSlots_[at] = Slot{key, k};
  ++constUsed_;
  constValue_.push_back(value);
  constLo_.push_back(lo);
  constHi_.push_back(hi);
  return add({Op::Const, k, 0});
}

void Tape::finish() {
  clauseSlots_ = {}, constSlots_ = {};  // construction is over (compile and shorten end here)
  clauseUsed_ = constUsed_ = 0;
  // Keep only the clauses the output (the last one added by the parser) needs, in order.
  const int32_t n = static_cast<int32_t>(clauses_.size());
  std::vector<char> live(n, 0);
  live[n - 1] = 1;
  for (int32_t i = n - 1; i >= 0; --i) {
    if (!live[i]) continue;
    const Clause& c = clauses_[i];
    if (isUnary(c.op)) live[c.a] = 1;
    else if (binary(c.op)) live[c.a] = live[c.b] = 1;
  }
  std::vector<int32_t> remap(n, -1);
  std::vector<Clause> out;
  for (int32_t i = 0; i < n; ++i) {
    if (!live[i]) continue;
    Clause c = clauses_[i];
    if (isUnary(c.op)) c.a = remap[c.a];
    else if (binary(c.op)) c.a = remap[c.a], c.b = remap[c.b];
    remap[i] = static_cast<int32_t>(out.size());
    out.push_back(c);
  }
  clauses_ = std::move(out);
  masks_.assign(clauses_.size(), 0);
  numChoices_ = 0;
  for (size_t i = 0; i < clauses_.size(); ++i) {
    const Clause& c = clauses_[i];
    if (c.op == Op::Var) masks_[i] = static_cast<uint8_t>(1u << c.a);
    else if (isUnary(c.op)) masks_[i] = masks_[c.a];
    else if (binary(c.op)) masks_[i] = masks_[c.a] | masks_[c.b];
    if (c.op == Op::Min || c.op == Op::Max) ++numChoices_;
  }
}

std::shared_ptr<const Tape> Tape::shorten(const uint8_t* choices) const {
  if (numChoices_ == 0) return nullptr;
  const int32_t n = static_cast<int32_t>(clauses_.size());
  bool any = false;
  for (int32_t i = 0; i < n; ++i)
    if ((clauses_[i].op == Op::Min || clauses_[i].op == Op::Max) && choices[i]) any = true;
  if (!any) return nullptr;
  std::vector<char> live(n, 0);
  live[n - 1] = 1;
  for (int32_t i = n - 1; i >= 0; --i) {
    if (!live[i]) continue;
    const Clause& c = clauses_[i];
    if ((c.op == Op::Min || c.op == Op::Max) && choices[i]) live[choices[i] == 1 ? c.a : c.b] = 1;
    else if (isUnary(c.op)) live[c.a] = 1;
    else if (binary(c.op)) live[c.a] = live[c.b] = 1;
  }
  auto t = std::make_shared<Tape>();
  t->variables_ = variables_;
  t->source_ = source_;
  std::vector<int32_t> remap(n, -1);
  t->clauses_.reserve(static_cast<size_t>(std::count(live.begin(), live.end(), 1)));
  for (int32_t i = 0; i < n; ++i) {
    if (!live[i]) continue;
    Clause c = clauses_[i];
    if ((c.op == Op::Min || c.op == Op::Max) && choices[i]) {
      remap[i] = remap[choices[i] == 1 ? c.a : c.b];
      continue;
    }
    if (isUnary(c.op)) c.a = remap[c.a];
    else if (binary(c.op)) c.a = remap[c.a], c.b = remap[c.b];
    remap[i] = static_cast<int32_t>(t->clauses_.size());
    t->clauses_.push_back(c);
  }
  // The output must be the last clause: when the output was a decided min/max it aliases an
  // earlier clause; copy it to the end as x + 0 would change semantics, so instead move by
  // finishing from that clause.
  // A decided min/max at the output aliases an earlier clause: nothing after it is needed.
  t->clauses_.resize(static_cast<size_t>(remap[n - 1]) + 1);
  t->finish();
  // only the constants still used, in order of first use
  std::vector<int32_t> cmap(constValue_.size(), -1);
  for (Clause& c : t->clauses_) {
    if (c.op != Op::Const) continue;
    if (cmap[c.a] < 0) {
      cmap[c.a] = static_cast<int32_t>(t->constValue_.size());
      t->constValue_.push_back(constValue_[c.a]);
      t->constLo_.push_back(constLo_[c.a]);
      t->constHi_.push_back(constHi_[c.a]);
    }
    c.a = cmap[c.a];
  }
  return t;
}

std::string Tape::toString() const {
  std::ostringstream o;
  for (size_t i = 0; i < clauses_.size(); ++i) {
    const Clause& c = clauses_[i];
    o << "$" << i << " = " << opName(c.op);
    if (c.op == Op::Const) o << " " << constValue_[c.a];
    else if (c.op == Op::Var) o << " " << variables_[c.a];
    else if (c.op == Op::PowInt) o << " $" << c.a << " " << c.b;
    else if (isUnary(c.op)) o << " $" << c.a;
    else o << " $" << c.a << " $" << c.b;
    o << "\n";
  }
  return o.str();
}

TapePtr compile(const std::string& expression, const std::string& variables) {
  if (variables.empty() || variables.size() > 3)
    throw std::invalid_argument("variables: expected 1 to 3 one-letter names like \"xy\", got \"" +
                                variables + "\"");
  for (size_t i = 0; i < variables.size(); ++i) {
    if (!std::isalpha(static_cast<unsigned char>(variables[i])))
      throw std::invalid_argument("variables: names must be letters, got \"" + variables + "\"");
    if (variables.find(variables[i], i + 1) != std::string::npos)
      throw std::invalid_argument("variables: repeated name in \"" + variables + "\"");
  }
  auto t = std::make_shared<Tape>();
  t->setVariables(variables);
  t->setSource(expression);
  Parser p(expression, variables, *t);
  int32_t out = p.parse();
  // Later clauses cannot be operands of `out` (SSA order): drop them, then compact.
  t->truncate(static_cast<size_t>(out) + 1);
  t->finish();
  return t;
}

}  // namespace lisse::implicit
