// Sim, the public object: every call goes to its SimImpl (reef/private/simimpl.hpp), so
// that users of reef/sim.hpp compile none of the private headers.
#include <reef/private/simimpl.hpp>

namespace reef {

Sim::Sim(MPI_Comm comm) : impl_(std::make_unique<SimImpl>(comm)) { impl_->self_ = this; }
Sim::~Sim() = default;

PetscErrorCode Sim::SetFromOptions() { return impl_->SetFromOptions(); }
PetscErrorCode Sim::AddShapeFromOptions(const char prefix[], PetscInt *index) { return impl_->AddShapeFromOptions(prefix, index); }
PetscErrorCode Sim::AddShapesFromOptions(const char prefix[], std::unique_ptr<Shape> fallback) { return impl_->AddShapesFromOptions(prefix, std::move(fallback)); }
PetscErrorCode Sim::AddShape(std::shared_ptr<const ShapeTemplate> t, PetscInt *index) { return impl_->AddShape(std::move(t), index); }
PetscErrorCode Sim::AddParticles(const std::vector<ParticleRecord> &parts) { return impl_->AddParticles(parts); }
PetscErrorCode Sim::SetUp() { return impl_->SetUp(); }
PetscErrorCode Sim::Step() { return impl_->Step(); }
PetscErrorCode Sim::Run() { return impl_->Run(); }
PetscErrorCode Sim::View(PetscViewer v) const { return impl_->View(v); }
MPI_Comm Sim::Comm() const { return impl_->Comm(); }
double Sim::Time() const { return impl_->Time(); }
PetscInt Sim::StepIndex() const { return impl_->StepIndex(); }
double Sim::Dt() const { return impl_->Dt(); }
void   Sim::Gravity(double g[3]) const { impl_->Gravity(g); }
double Sim::LocalDamping() const { return impl_->LocalDamping(); }
PetscInt Sim::StepsToRun() const { return impl_->StepsToRun(); }
double Sim::CriticalTimeStep() const { return impl_->CriticalTimeStep(); }
const ShapeLibrary &Sim::Shapes() const { return impl_->Shapes(); }
const Material &Sim::Mat() const { return impl_->Mat(); }
const Material &Sim::ShapeMaterial(PetscInt s) const { return impl_->ShapeMaterial(s); }
void Sim::SetShapeMaterial(PetscInt s, const std::string &name) {  impl_->SetShapeMaterial(s, name); }
ContactLaw &Sim::Law() { return impl_->Law(); }
const std::vector<std::unique_ptr<Wall>> &Sim::Walls() const { return impl_->Walls(); }
std::array<double, 3> Sim::DomainLo() const { return impl_->DomainLo(); }
std::array<double, 3> Sim::DomainHi() const { return impl_->DomainHi(); }
PetscErrorCode Sim::Stats(SimStats *s) { return impl_->Stats(s); }
PetscErrorCode Sim::Gather(std::vector<ParticleRecord> &parts) { return impl_->Gather(parts); }
PetscErrorCode Sim::Contacts(std::vector<PairReport> &pairs) { return impl_->Contacts(pairs); }
void Sim::SetRecordContacts(bool on) {  impl_->SetRecordContacts(on); }
void Sim::RequestStop() {  impl_->RequestStop(); }
PetscErrorCode Sim::SetParticleVelocity(int64_t gid, const double v[3], const double w[3]) { return impl_->SetParticleVelocity(gid, v, w); }
PetscErrorCode Sim::WakeAll(PetscInt *n) { return impl_->WakeAll(n); }
void Sim::SetDefaultTimeStepFraction(double f) {  impl_->SetDefaultTimeStepFraction(f); }
void Sim::SetDefaultSteps(PetscInt n) {  impl_->SetDefaultSteps(n); }
void Sim::SetStepHook(std::function<PetscErrorCode(Sim &)> hook) {  impl_->SetStepHook(std::move(hook)); }
PetscInt Sim::Removed() const { return impl_->Removed(); }
bool Sim::HasHistory() const { return impl_->HasHistory(); }
double Sim::WallSeconds() const { return impl_->WallSeconds(); }
PetscErrorCode Sim::WriteSnapshot() { return impl_->WriteSnapshot(); }
PetscErrorCode Sim::WriteCheckpoint(const std::string &path) { return impl_->WriteCheckpoint(path); }
PetscErrorCode Sim::AllowRestartChanges(const std::string &parts) { return impl_->AllowRestartChanges(parts); }
PetscErrorCode Sim::SceneDescription(std::vector<std::pair<std::string, std::string>> *parts) const { return impl_->SceneDescription(parts); }
PetscErrorCode Sim::WriteStateCSV(const std::string &path) { return impl_->WriteStateCSV(path); }
PetscInt Sim::StepsTaken() const { return impl_->StepsTaken(); }
void Sim::SetResumeNote(const std::string &note) {  impl_->SetResumeNote(note); }
bool Sim::Interrupted() const { return impl_->Interrupted(); }
void Sim::SetContactLaw(std::unique_ptr<ContactLaw> law) {  impl_->SetContactLaw(std::move(law)); }
void Sim::SetIntegrator(std::unique_ptr<Integrator> integ) {  impl_->SetIntegrator(std::move(integ)); }
void Sim::SetDetector(std::unique_ptr<Detector> det) { impl_->SetDetector(std::move(det)); }
void Sim::AddWall(std::unique_ptr<Wall> wall) {  impl_->AddWall(std::move(wall)); }
void Sim::SetWall(std::unique_ptr<Wall> wall) {  impl_->SetWall(std::move(wall)); }
void Sim::SetDefaultGravity(const double g[3]) {  impl_->SetDefaultGravity(g); }
void Sim::SetDefaultFinalTime(double t) {  impl_->SetDefaultFinalTime(t); }
void Sim::SetDefaultTimeStep(double dt) {  impl_->SetDefaultTimeStep(dt); }
void Sim::SetDefaultDensity(double rho) {  impl_->SetDefaultDensity(rho); }
void Sim::SetDomain(const double lo[3], const double hi[3]) {  impl_->SetDomain(lo, hi); }
void Sim::SetRemoveOutside(bool on) {  impl_->SetRemoveOutside(on); }
void Sim::SetRestartFile(const std::string &path) {  impl_->SetRestartFile(path); }
void Sim::SetFinalTime(double t) {  impl_->SetFinalTime(t); }
double Sim::FinalTime() const { return impl_->FinalTime(); }
const std::string &Sim::OutputFile() const { return impl_->OutputFile(); }
bool Sim::Restarted() const { return impl_->Restarted(); }
PetscErrorCode Sim::RemoveParticles(const std::function<bool(const ParticleRecord &)> &pred, PetscInt *n) { return impl_->RemoveParticles(pred, n); }
PetscErrorCode Sim::RemoveWallPlane(const std::string &name) { return impl_->RemoveWallPlane(name); }

} // namespace reef
