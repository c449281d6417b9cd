// The PostgreSQL engine (libpqxx 6.4): one connection per store, READ COMMITTED transactions, advisory locks
// for serialize() and try_hold(); a lost connection is an IoError and the next call connects again.
#include <fmt/format.h>

#include <pqxx/pqxx>
#include <type_traits>

#include "engines.hpp"
#include "procspace/models/error.hpp"

namespace procspace::storage {
namespace {

// `?` placeholders as PostgreSQL's $1, $2, ... (none inside '...' literals).
std::string numbered(const std::string& sql) {
  std::string out;
  int n = 0;
  bool quoted = false;
  for (const char c : sql) {
    if (c == '\'') quoted = !quoted;
    if (c == '?' && !quoted)
      out += fmt::format("${}", ++n);
    else
      out += c;
  }
  return out;
}

std::string trimmed(std::string message) {
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  for (char& c : message)
    if (c == '\n') c = ' ';
  return message;
}

Value cell(const pqxx::field& f) {
  if (f.is_null()) return std::monostate{};
  switch (f.type()) {
    case 16:  // bool
      return int64_t(f.as<bool>());
    case 20:  // int8
    case 21:  // int2
    case 23:  // int4
      return f.as<int64_t>();
    case 700:   // float4
    case 701:   // float8
    case 1700:  // numeric
      return f.as<double>();
    default:
      return std::string(f.c_str());
  }
}

class PostgresDatabase final : public Database {
 public:
  PostgresDatabase(const std::string& uri, Access access, std::string what)
      : Database(Engine::kPostgres, std::move(what), access == Access::kReadOnly), uri_(uri) {
    connection();  // a wrong URI or an absent server fails here
  }

  Result query(const std::string& sql, const std::vector<Value>& params) const override {
    return run([&](pqxx::transaction_base& t) {
      const pqxx::result r = exec(t, sql, params);
      Result out;
      for (pqxx::row_size_type c = 0; c < r.columns(); ++c) out.columns.emplace_back(r.column_name(c));
      for (const pqxx::row& row : r) {
        std::vector<Value>& cells = out.rows.emplace_back();
        for (const pqxx::field& f : row) cells.push_back(cell(f));
      }
      return out;
    });
  }

  int64_t execute(const std::string& sql, const std::vector<Value>& params) override {
    return run([&](pqxx::transaction_base& t) { return int64_t(exec(t, sql, params).affected_rows()); });
  }

  void exec_script(const std::string& sql) override {
    run([&](pqxx::transaction_base& t) { return t.exec(sql); });
  }

  void transaction(const std::function<void()>& fn) override {
    if (work_) return fn();
    pqxx::connection& c = connection();
    try {
      pqxx::work w(c);
      work_ = &w;
      try {
        fn();
      } catch (...) {
        work_ = nullptr;
        throw;  // w aborts
      }
      work_ = nullptr;
      w.commit();
    } catch (const pqxx::failure& e) {
      work_ = nullptr;
      fail(e);
    }
  }

  void serialize(const std::string& key) override {
    if (!work_) throw Error("storage: serialize() outside a transaction");
    query("SELECT pg_advisory_xact_lock(hashtextextended(?, 0))", {key});
  }

  bool try_hold(const std::string& key) override {
    if (held_.contains(key)) return true;
    if (!take(key)) return false;
    held_.insert(key);
    return true;
  }

  void release(const std::string& key) override {
    if (held_.erase(key) == 0) return;
    query("SELECT pg_advisory_unlock(hashtextextended(?, 0))", {key});
  }

  std::set<std::string> tables() const override {
    std::set<std::string> names;
    for (const auto& row :
         query("SELECT table_name FROM information_schema.tables WHERE table_schema = current_schema()", {})
             .rows)
      names.insert(std::get<std::string>(row[0]));
    return names;
  }

  std::set<std::string> columns(const std::string& table) const override {
    std::set<std::string> names;
    for (const auto& row : query("SELECT column_name FROM information_schema.columns WHERE table_schema = "
                                 "current_schema() AND table_name = ?",
                                 {table})
                               .rows)
      names.insert(std::get<std::string>(row[0]));
    return names;
  }

  const char* row_id() const override { return "ctid"; }

 private:
  static pqxx::result exec(pqxx::transaction_base& t, const std::string& sql,
                           const std::vector<Value>& params) {
    std::vector<std::string> text(params.size());
    std::vector<const char*> args(params.size(), nullptr);  // nullptr: NULL
    for (size_t i = 0; i < params.size(); ++i) {
      if (const auto* n = std::get_if<int64_t>(&params[i]))
        text[i] = std::to_string(*n);
      else if (const auto* d = std::get_if<double>(&params[i]))
        text[i] = fmt::format("{}", *d);  // shortest text that reads back the same double
      else if (const auto* s = std::get_if<std::string>(&params[i]))
        text[i] = *s;
      else
        continue;
      args[i] = text[i].c_str();
    }
    return t.exec_params(numbered(sql), pqxx::prepare::make_dynamic_params(args));
  }

  // fn(t) in the open transaction, else in an autocommit one; pqxx failures become procspace errors.
  template <class Fn>
  std::invoke_result_t<Fn, pqxx::transaction_base&> run(Fn&& fn) const {
    try {
      if (work_) return fn(*work_);
      pqxx::nontransaction t(connection());
      return fn(t);
    } catch (const pqxx::failure& e) {
      fail(e);
    }
  }

  [[noreturn]] void fail(const pqxx::failure& e) const {
    if (dynamic_cast<const pqxx::in_doubt_error*>(&e)) {
      lost_ = true;
      throw IoError(
          fmt::format("{}: the server went away during COMMIT, the write may or may not be stored ({})",
                      what(), trimmed(e.what())));
    }
    if (dynamic_cast<const pqxx::broken_connection*>(&e) || !conn_ || !conn_->is_open()) {
      lost_ = true;
      throw IoError(fmt::format(
          "{}: lost the connection to the PostgreSQL server ({}); this write is not stored, the next one "
          "connects again",
          what(), trimmed(e.what())));
    }
    throw IoError(fmt::format("{}: {}", what(), trimmed(e.what())));
  }

  // The connection, opened again (with this session's settings and held keys) after it was lost.
  pqxx::connection& connection() const {
    if (conn_ && !lost_) return *conn_;
    conn_.reset();
    try {
      conn_ = std::make_unique<pqxx::connection>(uri_);
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
      conn_->inhibit_reactivation(true);  // a silent reconnect would drop the held keys and read-only mode
#pragma GCC diagnostic pop
      pqxx::nontransaction t(*conn_);
      t.exec("SET client_min_messages = warning");  // no NOTICE for CREATE TABLE IF NOT EXISTS on stderr
      if (read_only()) t.exec("SET default_transaction_read_only = on");
      lost_ = false;
    } catch (const pqxx::failure& e) {
      conn_.reset();
      throw IoError(
          fmt::format("{}: cannot connect to the PostgreSQL server: {}", what(), trimmed(e.what())));
    }
    for (const std::string& key : held_)
      if (!take(key))
        throw IoError(
            fmt::format("{}: {} was taken by another connection while the server was away", what(), key));
    return *conn_;
  }

  bool take(const std::string& key) const {
    const Result r = query("SELECT pg_try_advisory_lock(hashtextextended(?, 0))", {key});
    return std::get<int64_t>(r.rows.at(0).at(0)) != 0;
  }

  std::string uri_;
  mutable std::unique_ptr<pqxx::connection> conn_;
  mutable bool lost_ = false;
  pqxx::work* work_ = nullptr;
  std::set<std::string> held_;
};

}  // namespace

std::unique_ptr<Database> open_postgres(const std::string& uri, Access access, std::string what) {
  return std::make_unique<PostgresDatabase>(uri, access, std::move(what));
}

}  // namespace procspace::storage
