#include "fjm/security/security.hpp"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "fjm/cli/exit_codes.hpp"

namespace fs = std::filesystem;

namespace fjm::security {

namespace {

[[noreturn]] void fail(const std::string& sentence) {
  throw ExitError(kExitSecurity, "security: " + sentence);
}

struct BioFree { void operator()(BIO* b) const { BIO_free(b); } };
struct X509Free { void operator()(X509* x) const { X509_free(x); } };
struct PkeyFree { void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); } };
struct StoreFree { void operator()(X509_STORE* s) const { X509_STORE_free(s); } };
struct CtxFree { void operator()(X509_STORE_CTX* c) const { X509_STORE_CTX_free(c); } };
struct Pkcs7Free { void operator()(PKCS7* p) const { PKCS7_free(p); } };
struct CrlFree { void operator()(X509_CRL* c) const { X509_CRL_free(c); } };
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;
using Pkey = std::unique_ptr<EVP_PKEY, PkeyFree>;

// The last OpenSSL error as text (empty if none), and the queue cleared.
std::string openssl_error() {
  unsigned long e = 0, last = 0;
  while ((e = ERR_get_error()) != 0) last = e;
  if (last == 0) return "";
  char buf[256];
  ERR_error_string_n(last, buf, sizeof buf);
  return buf;
}

std::string read_file(const std::string& what, const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    fail("the " + what + " '" + path +
         "' does not exist (make the files with deploy/security/make-pki.sh)");
  if (fs::is_directory(path, ec)) fail("the " + what + " '" + path + "' is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read the " + what + " '" + path + "': " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) fail("cannot read the " + what + " '" + path + "': " + std::strerror(errno));
  return s.str();
}

Bio mem_bio(const std::string& data) {
  return Bio(BIO_new_mem_buf(data.data(), static_cast<int>(data.size())));
}

Cert load_cert(const std::string& what, const std::string& path) {
  const std::string data = read_file(what, path);
  Bio bio = mem_bio(data);
  Cert c(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!c) fail("the " + what + " '" + path + "' is not a PEM certificate (" + openssl_error() + ")");
  return c;
}

std::string asn1_time(const ASN1_TIME* t) {
  Bio bio(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(bio.get(), t);
  char* p = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &p);
  return std::string(p, static_cast<size_t>(n));
}

std::string subject_of(X509* c) {
  Bio bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(c), 0, XN_FLAG_RFC2253);
  char* p = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &p);
  return std::string(p, static_cast<size_t>(n));
}

void check_dates(const std::string& what, const std::string& path, X509* c) {
  if (X509_cmp_current_time(X509_get0_notBefore(c)) >= 0)
    fail("the " + what + " '" + path + "' (" + subject_of(c) + ") is not valid yet: valid from " +
         asn1_time(X509_get0_notBefore(c)) + " (check this host's clock, or make it again)");
  if (X509_cmp_current_time(X509_get0_notAfter(c)) <= 0)
    fail("the " + what + " '" + path + "' (" + subject_of(c) + ") expired on " +
         asn1_time(X509_get0_notAfter(c)) +
         " (renew it: deploy/security/make-pki.sh DIR --rotate)");
}

using Store = std::unique_ptr<X509_STORE, StoreFree>;
Store store_with(X509* ca) {
  Store s(X509_STORE_new());
  X509_STORE_add_cert(s.get(), ca);
  return s;
}

// The XML text inside a signed (S/MIME) document, or a failure naming the file.
std::string verify_signed(const std::string& what, const std::string& path, X509* ca,
                          const std::string& ca_path) {
  const std::string data = read_file(what, path);
  Bio in = mem_bio(data);
  BIO* content_raw = nullptr;
  std::unique_ptr<PKCS7, Pkcs7Free> p7(SMIME_read_PKCS7(in.get(), &content_raw));
  Bio content(content_raw);
  if (!p7)
    fail("the " + what + " '" + path + "' is not an S/MIME signed document (" + openssl_error() +
         "; sign it with deploy/security/make-pki.sh)");
  Store store = store_with(ca);
  // No purpose override: Fast DDS verifies with the S/MIME purpose (the CA needs digitalSignature).
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1)
    fail("the signature of the " + what + " '" + path +
         "' does not verify with the permissions CA '" + ca_path +
         "': changed after signing, or signed by another CA (" + openssl_error() + ")");
  char* p = nullptr;
  const long n = BIO_get_mem_data(out.get(), &p);
  return std::string(p, static_cast<size_t>(n));
}

std::string between(const std::string& text, const std::string& open, const std::string& close) {
  const auto a = text.find(open);
  if (a == std::string::npos) return "";
  const auto b = text.find(close, a + open.size());
  if (b == std::string::npos) return "";
  std::string v = text.substr(a + open.size(), b - a - open.size());
  const auto first = v.find_first_not_of(" \t\r\n");
  const auto last = v.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? "" : v.substr(first, last - first + 1);
}

// An XML dateTime "2027-12-15T15:57:55" (UTC assumed, as make-pki.sh writes) compared with now.
bool parse_xml_time(const std::string& s, ASN1_TIME* out) {
  if (s.size() < 19) return false;
  std::string g = s.substr(0, 4) + s.substr(5, 2) + s.substr(8, 2) + s.substr(11, 2) +
                  s.substr(14, 2) + s.substr(17, 2) + "Z";
  return ASN1_GENERALIZEDTIME_set_string(out, g.c_str()) == 1;
}

// Seconds since the epoch of an ASN1_TIME (0 if it cannot be read).
std::time_t epoch_of(const ASN1_TIME* t) {
  std::tm tm{};
  if (t == nullptr || ASN1_TIME_to_tm(t, &tm) != 1) return 0;
  return timegm(&tm);
}

// Keeps the earliest end of validity, and what it is.
void earliest(Identity& id, std::time_t t, const std::string& what) {
  if (t > 0 && (id.expires_at == 0 || t < id.expires_at)) {
    id.expires_at = t;
    id.expires_what = what;
  }
}

// Refuses a private key that its owner's group or others may read or write, as ssh does.
void check_key_mode(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return;  // read_file reported it
  const unsigned mode = st.st_mode & 07777u;
  if ((mode & 077u) == 0) return;
  char m[8];
  std::snprintf(m, sizeof m, "%04o", mode);
  fail("the private key '" + path + "' is accessible by group or others (mode " + m +
       "): only its owner may read it (run: chmod 600 '" + path + "')");
}

// The role's certificate: plant, controller and memory run as CN=fjm-ROLE; a viewer under any
// name but those three (make-pki.sh --viewer NAME).
void check_role(const Files& f, const std::string& subject) {
  static const char* const services[] = {"plant", "controller", "memory"};
  bool is_service_role = false, is_service_subject = false;
  for (const char* r : services) {
    if (f.role == r) is_service_role = true;
    if (subject == std::string("CN=fjm-") + r) is_service_subject = true;
  }
  const std::string own = "CN=fjm-" + f.role;
  if (is_service_role && subject != own)
    fail("the identity in '" + f.dir + "' is " + subject + ", not fjm-" + f.role + "'s (" + own +
         "): give fjm-" + f.role + " its own directory (DIR/" + f.role +
         ") or make-pki.sh's top directory DIR");
  if (f.role == "viewer" && is_service_subject)
    fail("the identity in '" + f.dir + "' is the service identity " + subject +
         ", not a viewer's: give the viewer DIR/viewer or a directory of make-pki.sh --viewer NAME");
}

// The identity CA's CRL: signed by it, current, and not revoking cert. Returns how many
// certificates it revokes.
int check_crl(const Files& f, X509* ca, X509* cert) {
  const std::string what = "certificate revocation list";
  const std::string data = read_file(what, f.crl);
  Bio bio = mem_bio(data);
  std::unique_ptr<X509_CRL, CrlFree> crl(PEM_read_bio_X509_CRL(bio.get(), nullptr, nullptr, nullptr));
  if (!crl)
    fail("the " + what + " '" + f.crl + "' is not a PEM CRL (" + openssl_error() +
         "; make it with deploy/security/make-pki.sh DIR)");
  if (X509_CRL_verify(crl.get(), X509_get0_pubkey(ca)) != 1)
    fail("the " + what + " '" + f.crl + "' is not signed by the identity CA '" + f.identity_ca +
         "' (" + openssl_error() + "): it belongs to another PKI, or was changed");
  if (const ASN1_TIME* next = X509_CRL_get0_nextUpdate(crl.get());
      next != nullptr && X509_cmp_current_time(next) <= 0)
    fail("the " + what + " '" + f.crl + "' expired on " + asn1_time(next) +
         ": peers would refuse every certificate (make it again: deploy/security/make-pki.sh DIR)");
  X509_REVOKED* r = nullptr;
  if (X509_CRL_get0_by_cert(crl.get(), &r, cert) == 1) {
    std::string serial;
    std::unique_ptr<BIGNUM, decltype(&BN_free)> bn(
        ASN1_INTEGER_to_BN(X509_get0_serialNumber(cert), nullptr), &BN_free);
    if (char* hex = bn ? BN_bn2hex(bn.get()) : nullptr) {
      serial = hex;
      OPENSSL_free(hex);
    }
    fail("the identity certificate '" + f.cert + "' (" + subject_of(cert) + ", serial " + serial +
         ") was revoked on " + asn1_time(X509_REVOKED_get0_revocationDate(r)) + " by '" + f.crl +
         "': peers refuse it (use the identity's current files from deploy/security/make-pki.sh)");
  }
  const STACK_OF(X509_REVOKED)* all = X509_CRL_get_REVOKED(crl.get());
  return all ? sk_X509_REVOKED_num(all) : 0;
}

// The text of each <tag>...</tag> block, in order.
std::vector<std::string> blocks(const std::string& text, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  std::size_t at = 0;
  for (;;) {
    const auto a = text.find(open, at);
    if (a == std::string::npos) break;
    const auto b = text.find(close, a + open.size());
    if (b == std::string::npos) break;
    out.push_back(text.substr(a + open.size(), b - a - open.size()));
    at = b + close.size();
  }
  return out;
}

long long number_in(const std::string& text, long long def) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return def;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str() + first, &end, 10);
  return end == text.c_str() + first ? def : v;
}

}  // namespace

std::string file_uri(const std::string& path) { return "file://" + path; }

bool domains_cover(const std::string& xml, const std::string& rule_tag, int domain) {
  for (const std::string& rule : blocks(xml, rule_tag))
    for (const std::string& domains : blocks(rule, "domains")) {
      for (const std::string& id : blocks(domains, "id"))
        if (number_in(id, -1) == domain) return true;
      for (const std::string& range : blocks(domains, "id_range")) {
        const auto mins = blocks(range, "min"), maxs = blocks(range, "max");
        const long long lo = mins.empty() ? 0 : number_in(mins[0], 0);
        const long long hi = maxs.empty() ? (1LL << 31) : number_in(maxs[0], -1);
        if (lo <= domain && domain <= hi) return true;
      }
    }
  return false;
}

std::string role_of(const std::string& program) {
  const std::string name = fs::path(program).filename().string();
  return name.rfind("fjm-", 0) == 0 ? name.substr(4) : name;
}

Files locate(const std::string& dir, const std::string& role) {
  std::error_code ec;
  if (dir.empty()) fail("--security needs a directory");
  if (!fs::is_directory(dir, ec))
    fail("the security directory '" + dir +
         "' does not exist (make it with deploy/security/make-pki.sh " + dir + ")");
  fs::path base = fs::absolute(dir, ec);
  if (fs::is_directory(base / role, ec)) base /= role;
  Files f;
  f.dir = base.lexically_normal().string();
  f.role = role;
  auto at = [&](const char* name) { return (fs::path(f.dir) / name).string(); };
  f.identity_ca = at("identity_ca.cert.pem");
  f.cert = at("cert.pem");
  f.key = at("key.pem");
  f.permissions_ca = at("permissions_ca.cert.pem");
  f.governance = at("governance.p7s");
  f.permissions = at("permissions.p7s");
  if (fs::exists(at("identity_crl.pem"), ec)) f.crl = at("identity_crl.pem");
  return f;
}

Identity check(const Files& f, int domain) {
  ERR_clear_error();
  // 1. the certificates parse, are valid now, and the identity is the role's
  Cert ca = load_cert("identity CA certificate", f.identity_ca);
  check_dates("identity CA certificate", f.identity_ca, ca.get());
  Cert cert = load_cert("identity certificate", f.cert);
  check_dates("identity certificate", f.cert, cert.get());
  check_role(f, subject_of(cert.get()));
  Cert pca = load_cert("permissions CA certificate", f.permissions_ca);
  check_dates("permissions CA certificate", f.permissions_ca, pca.get());

  // 2. the private key parses and belongs to the certificate
  {
    const std::string data = read_file("private key", f.key);
    check_key_mode(f.key);
    Bio bio = mem_bio(data);
    Pkey key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key)
      fail("the private key '" + f.key + "' is not a PEM private key (" + openssl_error() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      fail("the private key '" + f.key + "' does not match the identity certificate '" + f.cert +
           "' (" + subject_of(cert.get()) + "): they come from different identities");
    }
  }

  // 3. the certificate is signed by the identity CA
  {
    Store store = store_with(ca.get());
    std::unique_ptr<X509_STORE_CTX, CtxFree> ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1) {
      const int err = X509_STORE_CTX_get_error(ctx.get());
      fail("the identity certificate '" + f.cert + "' (" + subject_of(cert.get()) +
           ") is not signed by the identity CA '" + f.identity_ca + "' (" +
           X509_verify_cert_error_string(err) + "): it belongs to another PKI");
    }
  }
  // ... and not revoked
  const int revoked = f.crl.empty() ? 0 : check_crl(f, ca.get(), cert.get());

  // 4. governance and permissions signed by the permissions CA
  const std::string gov = verify_signed("governance", f.governance, pca.get(), f.permissions_ca);
  if (gov.find("domain_access_rules") == std::string::npos)
    fail("the governance '" + f.governance + "' holds no domain_access_rules");
  const std::string perm =
      verify_signed("permissions file", f.permissions, pca.get(), f.permissions_ca);

  // 5. the permissions are this certificate's, and valid now
  const std::string subject = subject_of(cert.get());
  const std::string granted = between(perm, "<subject_name>", "</subject_name>");
  if (granted != subject)
    fail("the permissions file '" + f.permissions + "' grants '" + granted +
         "', not this certificate's subject '" + subject + "' (" + f.cert + ")");
  std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> t(ASN1_TIME_new(), &ASN1_TIME_free);
  const std::string nb = between(perm, "<not_before>", "</not_before>");
  const std::string na = between(perm, "<not_after>", "</not_after>");
  if (parse_xml_time(nb, t.get()) && X509_cmp_current_time(t.get()) >= 0)
    fail("the permissions file '" + f.permissions + "' is not valid before " + nb + " UTC");
  if (parse_xml_time(na, t.get()) && X509_cmp_current_time(t.get()) <= 0)
    fail("the permissions file '" + f.permissions + "' expired on " + na +
         " UTC (renew it: deploy/security/make-pki.sh DIR --rotate)");

  // 6. the domain is one a secured cell can use, and the governance and permissions cover it
  if (domain >= 0) {
    if (domain > kMaxSecuredDomain)
      fail("domain " + std::to_string(domain) + " cannot be secured: secured services run on " +
           "domain ids 0.." + std::to_string(kMaxSecuredDomain) +
           " (make-pki.sh's governance covers those, and Cyclone DDS 0.10 refuses a governance " +
           "naming 231 or 232): choose --domain or FJM_DOMAIN in that range");
    if (!domains_cover(gov, "domain_rule", domain))
      fail("the governance '" + f.governance + "' has no rule for domain " +
           std::to_string(domain) + ": choose a domain it covers (make-pki.sh's: 0.." +
           std::to_string(kMaxSecuredDomain) + ")");
    if (!domains_cover(perm, "allow_rule", domain))
      fail("the permissions file '" + f.permissions + "' allows nothing on domain " +
           std::to_string(domain) + ": choose a domain it covers (make-pki.sh's: 0.." +
           std::to_string(kMaxSecuredDomain) + ")");
  }

  Identity id;
  id.subject = subject;
  id.not_after = asn1_time(X509_get0_notAfter(cert.get()));
  id.revoked = revoked;
  earliest(id, epoch_of(X509_get0_notAfter(cert.get())), "the identity certificate '" + f.cert + "'");
  earliest(id, epoch_of(X509_get0_notAfter(ca.get())), "the identity CA certificate '" + f.identity_ca + "'");
  earliest(id, epoch_of(X509_get0_notAfter(pca.get())), "the permissions CA certificate '" + f.permissions_ca + "'");
  if (parse_xml_time(na, t.get()))
    earliest(id, epoch_of(t.get()), "the permissions file '" + f.permissions + "'");
  if (char* s = X509_NAME_oneline(X509_get_subject_name(ca.get()), nullptr, 0)) {
    id.ca_subject = s;
    OPENSSL_free(s);
  }
  return id;
}

}  // namespace fjm::security
